//! Packages one FMI 2.0 Co-Simulation FMU per `modelDescription/<modelIdentifier>.xml`.
//!
//!     cargo run --release --bin package [-- [--out DIR] [MODEL ...]]
//!
//! Every FMU gets the same cdylib (`libdct_fmu.so`, which selects the model by GUID at
//! fmi2Instantiate), the XML verbatim, the files under `resources/<modelIdentifier>/` and a
//! documentation page generated from the XML plus the hand-written `docs/fmu/<modelIdentifier>.html`.
//! The archive is deterministic: sorted entries, fixed timestamps and permissions, so the same
//! sources give a byte-identical FMU.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::SystemTime;

use dct_codegen::xml_tree::{self, Element};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, System, ZipWriter};

/// The repository (workspace root) this binary was built from.
const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

const USAGE: &str = "\
usage: cargo run --release --bin package [-- [--out DIR] [--binaries BIN] [MODEL ...]]

Builds <DIR>/<modelIdentifier>.fmu (DIR defaults to fmus/ in the repository) for every
modelDescription/*.xml, or only for the models named. With --binaries, every FMU ships
BIN/<platform>/dct_fmu.<so|dll|dylib> for each platform folder in BIN (what scripts/binaries
builds: linux64, aarch64-linux, win64, darwin64); without it, the native release cdylib only.";

/// An FMI platform folder the packager knows: its name, the binary's file extension, and how to
/// recognise a binary built for it from its first bytes.
struct Platform {
    folder: &'static str,
    extension: &'static str,
    format: fn(&[u8]) -> bool,
}

const ELF_X86_64: u16 = 62;
const ELF_AARCH64: u16 = 183;

/// A little-endian 64-bit ELF shared object for `machine`.
fn is_elf64(bytes: &[u8], machine: u16) -> bool {
    bytes.len() > 20 && bytes.starts_with(b"\x7fELF\x02\x01") && u16::from_le_bytes([bytes[18], bytes[19]]) == machine
}

/// A PE image for x86-64 (the "PE\0\0" header at the offset in the DOS header, machine 0x8664).
fn is_pe_x86_64(bytes: &[u8]) -> bool {
    let Some(offset) = bytes.get(0x3c..0x40).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize) else {
        return false;
    };
    bytes.starts_with(b"MZ")
        && bytes.get(offset..offset + 6).is_some_and(|h| h[..4] == *b"PE\0\0" && h[4..6] == [0x64, 0x86])
}

/// A universal Mach-O holding an x86_64 and an arm64 slice (fat header, big-endian).
fn is_universal_macho(bytes: &[u8]) -> bool {
    const CPU_X86_64: u32 = 0x0100_0007;
    const CPU_ARM64: u32 = 0x0100_000c;
    let word = |i: usize| bytes.get(i..i + 4).map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]));
    if word(0) != Some(0xcafe_babe) {
        return false;
    }
    let n = word(4).unwrap_or(0) as usize;
    let cpus: Vec<u32> = (0..n.min(8)).filter_map(|k| word(8 + 20 * k)).collect();
    cpus.contains(&CPU_X86_64) && cpus.contains(&CPU_ARM64)
}

/// The platforms an FMU ships (FMI 2.0.4 §2.1: linux64, win64, darwin64; aarch64 Linux under
/// the FMI 3 tuple name that FMI 2.0.4 recommends for further platforms).
const PLATFORMS: &[Platform] = &[
    Platform { folder: "linux64", extension: "so", format: |b| is_elf64(b, ELF_X86_64) },
    Platform { folder: "aarch64-linux", extension: "so", format: |b| is_elf64(b, ELF_AARCH64) },
    Platform { folder: "win64", extension: "dll", format: is_pe_x86_64 },
    Platform { folder: "darwin64", extension: "dylib", format: is_universal_macho },
];

/// The platform folder of the binary this packager was built for (packaging without
/// `--binaries`: the native cdylib only).
fn native_platform() -> Result<&'static Platform, String> {
    let folder = match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "aarch64") => "aarch64-linux",
        ("windows", "x86_64") => "win64",
        (os, arch) => return Err(format!("no FMI 2.0 platform folder for a native {os}/{arch} build; use --binaries")),
    };
    Ok(PLATFORMS.iter().find(|p| p.folder == folder).expect("listed"))
}

/// One binary to ship: its platform and its bytes.
struct Binary {
    platform: &'static Platform,
    bytes: Vec<u8>,
}

/// `dir/<platform>/dct_fmu.<extension>` for every known platform folder present in `dir`
/// (what scripts/binaries writes), each checked to be built for its platform and not older
/// than the library's sources. A folder the packager does not know is an error.
fn read_binaries(dir: &Path, sources: &[PathBuf]) -> Result<Vec<Binary>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("--binaries {}: {e}", dir.display()))?;
    let mut folders: Vec<String> =
        entries.flatten().filter(|e| e.path().is_dir()).filter_map(|e| e.file_name().into_string().ok()).collect();
    folders.sort();
    let mut binaries = Vec::new();
    for folder in folders {
        let platform = PLATFORMS.iter().find(|p| p.folder == folder).ok_or_else(|| {
            let known: Vec<&str> = PLATFORMS.iter().map(|p| p.folder).collect();
            format!("{}: unknown platform folder {folder} (known: {})", dir.display(), known.join(", "))
        })?;
        let path = dir.join(&folder).join(format!("dct_fmu.{}", platform.extension));
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        if !(platform.format)(&bytes) {
            return Err(format!("{} is not a binary for {folder}", path.display()));
        }
        check_fresh(&path, sources, "rebuild it with scripts/binaries")?;
        binaries.push(Binary { platform, bytes });
    }
    if binaries.is_empty() {
        return Err(format!("--binaries {}: no platform folder with a dct_fmu library", dir.display()));
    }
    // Ship in the order of PLATFORMS (the documentation lists them so).
    binaries.sort_by_key(|b| PLATFORMS.iter().position(|p| p.folder == b.platform.folder));
    Ok(binaries)
}

/// `path` must be at least as new as every file in `sources`.
fn check_fresh(path: &Path, sources: &[PathBuf], hint: &str) -> Result<(), String> {
    let built = modified(path).ok_or_else(|| format!("{} does not exist; {hint}", path.display()))?;
    match sources.iter().find(|s| s.is_file() && modified(s).is_some_and(|t| t > built)) {
        Some(source) => Err(format!("{} is older than {}; {hint}", path.display(), source.display())),
        None => Ok(()),
    }
}

struct Options {
    out: PathBuf,
    binaries: Option<PathBuf>,
    models: Vec<String>,
}

fn parse_args() -> Result<Options, String> {
    let mut out = Path::new(REPO).join("fmus");
    let mut binaries = None;
    let mut models = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            "--out" | "-o" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            _ if arg.starts_with("--out=") => out = PathBuf::from(&arg["--out=".len()..]),
            "--binaries" => binaries = Some(PathBuf::from(args.next().ok_or("--binaries needs a directory")?)),
            _ if arg.starts_with("--binaries=") => binaries = Some(PathBuf::from(&arg["--binaries=".len()..])),
            _ if arg.starts_with('-') => return Err(format!("unknown option {arg}\n\n{USAGE}")),
            _ => models.push(arg),
        }
    }
    Ok(Options { out, binaries, models })
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// The source files the cdylib was built from: cargo's dep-info file beside it lists exactly the
/// files rustc read, less those build.rs generated into the target folder (rewritten by every
/// build, whichever platform it is for); without it, everything under src/ except the binaries.
fn library_sources(library: &Path) -> Vec<PathBuf> {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| PathBuf::from("target"), PathBuf::from);
    let target = Path::new(REPO).join(target); // joining an absolute path gives that path
    let mut files = dep_info_sources(library);
    files.retain(|f| !f.starts_with(&target));
    files
}

fn dep_info_sources(library: &Path) -> Vec<PathBuf> {
    if let Ok(text) = std::fs::read_to_string(library.with_extension("d")) {
        if let Some((_, deps)) = text.lines().next().and_then(|line| line.split_once(": ")) {
            let mut files = Vec::new();
            let mut current = String::new();
            let mut chars = deps.chars().peekable();
            while let Some(c) = chars.next() {
                match c {
                    '\\' if chars.peek() == Some(&' ') => current.push(chars.next().unwrap()),
                    ' ' => {
                        if !current.is_empty() {
                            files.push(PathBuf::from(std::mem::take(&mut current)));
                        }
                    }
                    _ => current.push(c),
                }
            }
            if !current.is_empty() {
                files.push(PathBuf::from(current));
            }
            return files;
        }
    }
    let mut files = vec![Path::new(REPO).join("build.rs")];
    let mut stack = vec![Path::new(REPO).join("src"), Path::new(REPO).join("modelDescription")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                if path != Path::new(REPO).join("src/bin") {
                    stack.push(path);
                }
            } else {
                files.push(path);
            }
        }
    }
    files
}

/// The cdylib, freshly built, next to this executable in target/<profile>/.
///
/// `cargo run --bin package` builds the library only as a dependency of this binary, and cargo
/// then leaves the cdylib in target/<profile>/deps/ without copying it up to target/<profile>/.
/// So this asks cargo to build the lib target itself (a no-op apart from that copy, since the
/// library was just built) and then checks the file is at least as new as its sources.
fn find_library() -> Result<PathBuf, String> {
    let hint = "build it with `cargo run --release --bin package` (cargo builds the library first)";
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    let folder = exe.parent().ok_or("executable has no folder")?;
    let profile = match folder.file_name().and_then(|n| n.to_str()) {
        Some("debug") => "dev",
        Some(name) => name,
        None => "release",
    };
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    // The library with the features this packager was built with (the test-only Toy model).
    let features: &[&str] = if cfg!(feature = "toy-model") { &["--features", "toy-model"] } else { &[] };
    let status = std::process::Command::new(&cargo)
        .current_dir(REPO)
        .args(["build", "--quiet", "-p", "dct-fmu", "--lib", "--profile", profile])
        .args(features)
        .status();
    match status {
        Ok(s) if s.success() => {}
        Ok(s) => return Err(format!("`cargo build --lib --profile {profile}` failed ({s})")),
        Err(e) => eprintln!("warning: cannot run {}: {e}; packaging the library as it is", cargo.to_string_lossy()),
    }
    let name = format!("{}dct_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    let library = folder.join(name);
    check_fresh(&library, &library_sources(&library), hint)?;
    Ok(library)
}

/// One modelDescription file, parsed.
struct Model {
    identifier: String,
    xml_bytes: Vec<u8>,
    root: Element,
}

/// The models the library was built with (their XML files: `generated::SOURCES`), or only those
/// named in `filter`.
fn read_models(filter: &[String]) -> Result<Vec<Model>, String> {
    let mut models = Vec::new();
    for source in dct_fmu::generated::SOURCES {
        let path = Path::new(REPO).join(source);
        let xml_bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let text = std::str::from_utf8(&xml_bytes).map_err(|e| format!("{}: not UTF-8: {e}", path.display()))?;
        let root = xml_tree::parse(text).map_err(|e| format!("{}: {e}", path.display()))?;
        let identifier = root
            .child("CoSimulation")
            .and_then(|cs| cs.attr("modelIdentifier"))
            .ok_or_else(|| format!("{}: no CoSimulation modelIdentifier", path.display()))?
            .to_owned();
        models.push(Model { identifier, xml_bytes, root });
    }
    for wanted in filter {
        if !models.iter().any(|m| &m.identifier == wanted) {
            let known: Vec<_> = models.iter().map(|m| m.identifier.as_str()).collect();
            return Err(format!("no model {wanted} (modelDescription/{wanted}.xml); models: {}", known.join(", ")));
        }
    }
    models.retain(|m| filter.is_empty() || filter.contains(&m.identifier));
    Ok(models)
}

/// Every file under `dir`, as (path relative to `dir` with `/`, contents), sorted.
fn read_tree(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut files = Vec::new();
    if !dir.is_dir() {
        return Ok(files);
    }
    let mut stack = vec![(dir.to_path_buf(), String::new())];
    while let Some((folder, prefix)) = stack.pop() {
        for entry in std::fs::read_dir(&folder).map_err(|e| format!("{}: {e}", folder.display()))? {
            let entry = entry.map_err(|e| format!("{}: {e}", folder.display()))?;
            let path = entry.path();
            let name = entry
                .file_name()
                .into_string()
                .map_err(|n| format!("{}: file name {n:?} is not UTF-8", folder.display()))?;
            let relative = format!("{prefix}{name}");
            if path.is_dir() {
                stack.push((path, format!("{relative}/")));
            } else {
                files.push((relative, std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?));
            }
        }
    }
    files.sort();
    Ok(files)
}

/// A file of the archive: path inside the FMU, contents, unix mode.
struct Entry {
    path: String,
    data: Vec<u8>,
    mode: u32,
}

/// Writes the entries, their parent folders and `extra_folders` (each ending in `/`) as a
/// deterministic zip archive.
fn zip_archive(mut entries: Vec<Entry>, extra_folders: &[&str]) -> Result<Vec<u8>, String> {
    entries.sort_by(|a, b| a.path.cmp(&b.path));
    let mut folders: std::collections::BTreeSet<String> = extra_folders.iter().map(|f| (*f).to_owned()).collect();
    for entry in &entries {
        let mut end = 0;
        while let Some(i) = entry.path[end..].find('/') {
            end += i + 1;
            folders.insert(entry.path[..end].to_owned());
        }
    }
    let mut items: Vec<(&str, Option<&Entry>)> = folders.iter().map(|f| (f.as_str(), None)).collect();
    items.extend(entries.iter().map(|e| (e.path.as_str(), Some(e))));
    items.sort_by(|a, b| a.0.cmp(b.0));

    let base =
        SimpleFileOptions::default().system(System::Unix).last_modified_time(DateTime::DEFAULT).large_file(false);
    let mut writer = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let error = |e: zip::result::ZipError| format!("zip: {e}");
    for (path, entry) in items {
        debug_assert!(!path.starts_with('/') && !path.starts_with("./") && !path.contains('\\'));
        match entry {
            None => writer.add_directory(path, base.unix_permissions(0o755)).map_err(error)?,
            Some(entry) => {
                let options = base
                    .compression_method(CompressionMethod::Deflated)
                    .compression_level(Some(9))
                    .unix_permissions(entry.mode);
                writer.start_file(path, options).map_err(error)?;
                writer.write_all(&entry.data).map_err(|e| format!("zip: {e}"))?;
            }
        }
    }
    Ok(writer.finish().map_err(error)?.into_inner())
}

fn package(model: &Model, binaries: &[Binary], out: &Path) -> Result<String, String> {
    let id = &model.identifier;
    let guid = model.root.attr("guid").unwrap_or("");
    if !dct_fmu::generated::ALL.iter().any(|d| d.model_identifier == id.as_str() && d.guid == guid) {
        return Err(format!(
            "modelDescription/{id}.xml (guid {guid}) is not the interface the library was built with; \
             rebuild with `cargo run --release --bin package`"
        ));
    }
    let resources = read_tree(&Path::new(REPO).join("resources").join(id))?;
    let summary_path = Path::new(REPO).join("docs/fmu").join(format!("{id}.html"));
    let summary = match std::fs::read_to_string(&summary_path) {
        Ok(text) => Some(text),
        Err(_) => {
            eprintln!("warning: {} is missing; the documentation has no model summary", summary_path.display());
            None
        }
    };
    let binary_entries: Vec<Entry> = binaries
        .iter()
        .map(|b| Entry {
            path: format!("binaries/{}/{id}.{}", b.platform.folder, b.platform.extension),
            data: b.bytes.clone(),
            mode: 0o755,
        })
        .collect();
    let description =
        dct_fmu::generated::ALL.iter().copied().find(|d| d.model_identifier == id.as_str()).expect("checked above");
    let resource_dir = Path::new(REPO).join("resources").join(id);
    let resource_uri = resource_dir.is_dir().then(|| format!("file://{}", resource_dir.display()));
    let reference = reference::generate(description, resource_uri.as_deref())
        .map_err(|e| format!("{id}: reference results: {e}"))?;
    // FMI cross-check layout (modelica/fmi-cross-check), inside the FMU's documentation folder.
    let mut reference_files = vec![
        (format!("documentation/{id}_ref.csv"), reference.ref_csv),
        (format!("documentation/{id}_ref.opt"), reference.opt),
    ];
    if let Some(inputs) = reference.in_csv {
        reference_files.push((format!("documentation/{id}_in.csv"), inputs));
    }
    let mut files_listed: Vec<String> = vec!["modelDescription.xml".into()];
    files_listed.extend(binary_entries.iter().map(|e| e.path.clone()));
    files_listed.extend(resources.iter().map(|(p, _)| format!("resources/{p}")));
    files_listed.extend(reference_files.iter().map(|(p, _)| p.clone()));
    let html = documentation::page(&model.root, summary.as_deref(), &files_listed);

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

    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let target = out.join(format!("{id}.fmu"));
    let temporary = out.join(format!(".{id}.fmu.partial"));
    std::fs::write(&temporary, &archive).map_err(|e| format!("{}: {e}", temporary.display()))?;
    std::fs::rename(&temporary, &target).map_err(|e| format!("{}: {e}", target.display()))?;
    let n_variables = model.root.child("ModelVariables").map_or(0, |v| v.children_named("ScalarVariable").count());
    let shown = std::env::current_dir()
        .ok()
        .and_then(|d| target.strip_prefix(d).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| target.clone());
    Ok(format!(
        "{}: {} variables, {n_resources} resource file{}, binaries for {}, {:.1} MiB, guid {guid}",
        shown.display(),
        n_variables,
        if n_resources == 1 { "" } else { "s" },
        binaries.iter().map(|b| b.platform.folder).collect::<Vec<_>>().join(", "),
        archive.len() as f64 / (1024.0 * 1024.0)
    ))
}

fn run() -> Result<(), String> {
    let options = parse_args()?;
    let library = find_library()?;
    let binaries = match &options.binaries {
        Some(dir) => read_binaries(dir, &library_sources(&library))?,
        None => {
            let bytes = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
            vec![Binary { platform: native_platform()?, bytes }]
        }
    };
    let models = read_models(&options.models)?;
    if models.is_empty() {
        return Err("no modelDescription/*.xml found".into());
    }
    for model in &models {
        let line = package(model, &binaries, &options.out).map_err(|e| format!("{}: {e}", model.identifier))?;
        println!("{line}");
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("package: error: {message}");
            ExitCode::FAILURE
        }
    }
}

mod documentation;
mod reference;

#[cfg(test)]
mod tests {
    use super::documentation::{escape, significant};
    use super::*;

    #[test]
    fn recognises_each_platform_binary_by_its_header() {
        let mut elf = vec![0u8; 64];
        elf[..6].copy_from_slice(b"\x7fELF\x02\x01");
        elf[18..20].copy_from_slice(&ELF_AARCH64.to_le_bytes());
        let mut pe = vec![0u8; 0x100];
        pe[..2].copy_from_slice(b"MZ");
        pe[0x3c..0x40].copy_from_slice(&0x80u32.to_le_bytes());
        pe[0x80..0x86].copy_from_slice(b"PE\0\0\x64\x86");
        let mut fat = vec![0u8; 64];
        fat[..8].copy_from_slice(&[0xca, 0xfe, 0xba, 0xbe, 0, 0, 0, 2]);
        fat[8..12].copy_from_slice(&0x0100_0007u32.to_be_bytes());
        fat[28..32].copy_from_slice(&0x0100_000cu32.to_be_bytes());
        let accepts =
            |folder: &str, bytes: &[u8]| (PLATFORMS.iter().find(|p| p.folder == folder).unwrap().format)(bytes);
        assert!(accepts("aarch64-linux", &elf) && !accepts("linux64", &elf));
        assert!(accepts("win64", &pe) && !accepts("win64", &pe[..0x84]));
        assert!(accepts("darwin64", &fat) && !accepts("darwin64", &fat[..20]), "a fat file needs both slices");
        for p in PLATFORMS {
            assert!(!(p.format)(b"MZ") && !(p.format)(&[]), "{}", p.folder);
        }
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(escape(r#"a<b & "c" 'd'>"#), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
    }

    #[test]
    fn formats_significant_digits() {
        assert_eq!(significant(80.00000000000001, 6), "80");
        assert_eq!(significant(0.08809523809523, 4), "0.0881");
        assert_eq!(significant(1.0e-9, 3), "1e-9");
        assert_eq!(significant(-12.5, 6), "-12.5");
    }

    #[test]
    fn archive_is_deterministic_and_sorted() {
        let entries = || {
            vec![
                Entry { path: "modelDescription.xml".into(), data: b"<x/>".to_vec(), mode: 0o644 },
                Entry { path: "binaries/linux64/M.so".into(), data: vec![7; 1000], mode: 0o755 },
                Entry { path: "resources/a/b.csv".into(), data: b"1,2\n".to_vec(), mode: 0o644 },
            ]
        };
        let first = zip_archive(entries(), &[]).unwrap();
        assert_eq!(first, zip_archive(entries(), &[]).unwrap());
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(first)).unwrap();
        let names: Vec<String> =
            (0..archive.len()).map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned()).collect();
        assert_eq!(
            names,
            [
                "binaries/",
                "binaries/linux64/",
                "binaries/linux64/M.so",
                "modelDescription.xml",
                "resources/",
                "resources/a/",
                "resources/a/b.csv"
            ]
        );
    }

    #[test]
    fn documents_every_variable_of_every_model() {
        for model in read_models(&[]).unwrap() {
            let html = documentation::page(&model.root, Some("<p>summary</p>"), &[]);
            for sv in model.root.child("ModelVariables").unwrap().children_named("ScalarVariable") {
                assert!(
                    html.contains(&format!("id=\"var-{}\"", sv.attr("name").unwrap())),
                    "{}",
                    sv.attr("name").unwrap()
                );
            }
            assert!(html.contains(model.root.attr("guid").unwrap()));
        }
    }
}
