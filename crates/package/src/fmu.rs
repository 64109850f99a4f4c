//! One FMU: its files, assembled and written as a deterministic archive.

use std::path::Path;

use crate::archive::{read_tree, zip_archive, Entry};
use crate::documentation::{ModelDocument, Renderer};
use crate::models::Model;
use crate::platforms::Binary;
use crate::{reference, repo};

/// The reference results of the model, as the files of the FMI cross-check layout
/// (modelica/fmi-cross-check) inside the FMU's documentation folder.
fn reference_files(model: &Model) -> Result<Vec<(String, String)>, String> {
    let id = model.identifier();
    let description = dct_fmu::generated::ALL
        .iter()
        .copied()
        .find(|d| d.model_identifier == id && d.guid == model.interface.guid)
        .ok_or_else(|| {
            format!(
                "modelDescription/{id}.xml (guid {}) is not the interface the library was built with; \
                 rebuild with `cargo run --release --bin package`",
                model.interface.guid
            )
        })?;
    let resource_dir = repo().join("resources").join(id);
    let resource_uri = resource_dir.is_dir().then(|| format!("file://{}", resource_dir.display()));
    let reference =
        reference::generate(description, resource_uri.as_deref()).map_err(|e| format!("reference results: {e}"))?;
    let mut files = vec![
        (format!("documentation/{id}_ref.csv"), reference.ref_csv),
        (format!("documentation/{id}_ref.opt"), reference.opt),
    ];
    if let Some(inputs) = reference.in_csv {
        files.push((format!("documentation/{id}_in.csv"), inputs));
    }
    Ok(files)
}

/// Writes `out/<Model>.fmu`; returns a one-line summary.
pub fn package(
    model: &Model,
    binaries: &[Binary],
    renderer: &Renderer,
    model_document: &ModelDocument,
    out: &Path,
) -> Result<String, String> {
    let id = model.identifier();
    let resources = read_tree(&repo().join("resources").join(id))?;
    let binary_entries: Vec<Entry> = binaries
        .iter()
        .map(|b| Entry {
            path: format!("binaries/{}/{id}.{}", b.platform.folder, b.platform.extension),
            data: b.bytes.clone(),
            mode: 0o755,
        })
        .collect();
    let reference_files = reference_files(model)?;
    let mut files_listed: Vec<String> = vec!["modelDescription.xml".into()];
    files_listed.extend(binary_entries.iter().map(|e| e.path.clone()));
    files_listed.extend(resources.iter().map(|(p, _)| format!("resources/{p}")));
    files_listed.extend(reference_files.iter().map(|(p, _)| p.clone()));
    let html = renderer.fmu_page(&model.interface, Some(model_document), &files_listed)?;

    let mut entries = vec![
        Entry { path: "modelDescription.xml".into(), data: model.xml_bytes.clone(), mode: 0o644 },
        Entry { path: "documentation/index.html".into(), data: html.into_bytes(), mode: 0o644 },
    ];
    entries.extend(binary_entries);
    entries.extend(reference_files.into_iter().map(|(path, text)| Entry {
        path,
        data: text.into_bytes(),
        mode: 0o644,
    }));
    let n_resources = resources.len();
    entries.extend(resources.into_iter().map(|(p, data)| Entry { path: format!("resources/{p}"), data, mode: 0o644 }));
    // resources/ is always there, so the resource location an importer passes exists.
    let archive = zip_archive(entries, &["resources/"])?;
    let target = write_atomically(out, id, &archive)?;
    let shown = std::env::current_dir()
        .ok()
        .and_then(|d| target.strip_prefix(d).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| target.clone());
    Ok(format!(
        "{}: {} variables, {n_resources} resource file{}, binaries for {}, {:.1} MiB, guid {}",
        shown.display(),
        model.interface.vars.len(),
        if n_resources == 1 { "" } else { "s" },
        binaries.iter().map(|b| b.platform.folder).collect::<Vec<_>>().join(", "),
        archive.len() as f64 / (1024.0 * 1024.0),
        model.interface.guid
    ))
}

/// `out/<id>.fmu`, written under a temporary name and renamed (an importer never sees half a file).
fn write_atomically(out: &Path, id: &str, archive: &[u8]) -> Result<std::path::PathBuf, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let target = out.join(format!("{id}.fmu"));
    let temporary = out.join(format!(".{id}.fmu.partial"));
    std::fs::write(&temporary, archive).map_err(|e| format!("{}: {e}", temporary.display()))?;
    std::fs::rename(&temporary, &target).map_err(|e| format!("{}: {e}", target.display()))?;
    Ok(target)
}
