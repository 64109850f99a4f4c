//! The FMU archive: a deterministic zip (sorted entries, fixed timestamps and permissions), so
//! the same sources give a byte-identical FMU.

use std::io::Write as _;
use std::path::Path;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, System, ZipWriter};

/// Every file under `dir`, as (path relative to `dir` with `/`, contents), sorted.
pub fn read_tree(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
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
pub struct Entry {
    pub path: String,
    pub data: Vec<u8>,
    pub mode: u32,
}

/// Writes the entries, their parent folders and `extra_folders` (each ending in `/`) as a
/// deterministic zip archive.
pub fn zip_archive(mut entries: Vec<Entry>, extra_folders: &[&str]) -> Result<Vec<u8>, String> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
