//! `file:` URIs (RFC 3986) to local paths: the `fmuResourceLocation`, and any parameter a model
//! lets name a file by URI (one parser for all of them).
//!
//! Accepted: `file:///abs/path`, `file:/abs/path`, `file://localhost/abs/path` (host compared
//! case-insensitively), the scheme in any case, percent-encoded bytes (`%20`, `%C3%A9`, ...)
//! decoded, a `?query` or `#fragment` dropped. On Windows `file:///C:/dir` becomes `C:/dir`
//! and `file://server/share` a UNC path. Anything else (another scheme, a relative path, a
//! remote host on Unix, a malformed `%`) is an error message: the instance then has no
//! resource folder and logs it as a warning.

use std::path::PathBuf;

pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    path_from_file_uri(uri).map_err(|e| format!("fmuResourceLocation {e}"))
}

/// Does `text` start with the `file:` scheme (in any case)?
pub fn is_file_uri(text: &str) -> bool {
    text.get(..5).is_some_and(|scheme| scheme.eq_ignore_ascii_case("file:"))
}

/// The local path of a `file:` URI; the message quotes the URI.
pub fn path_from_file_uri(uri: &str) -> Result<PathBuf, String> {
    let Some(colon) = uri.find(':') else {
        return Err(format!("\"{uri}\" is not a URI (no scheme)"));
    };
    let (scheme, rest) = (&uri[..colon], &uri[colon + 1..]);
    if !scheme.eq_ignore_ascii_case("file") {
        return Err(format!("\"{uri}\" is not a file: URI (scheme \"{scheme}\")"));
    }
    let rest = rest.split(['?', '#']).next().unwrap_or("");
    let (host, path) = if let Some(after) = rest.strip_prefix("//") {
        match after.find('/') {
            Some(slash) => (&after[..slash], &after[slash..]),
            None => (after, ""),
        }
    } else {
        ("", rest)
    };
    if !path.starts_with('/') {
        return Err(format!("\"{uri}\" has no absolute path"));
    }
    let host = if host.eq_ignore_ascii_case("localhost") { "" } else { host };
    let bytes = percent_decode(path).map_err(|e| format!("\"{uri}\": {e}"))?;
    to_path(host, bytes).map_err(|e| format!("\"{uri}\": {e}"))
}

fn percent_decode(text: &str) -> Result<Vec<u8>, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            let value = hex.and_then(|h| u8::from_str_radix(h, 16).ok());
            match value {
                Some(v) => out.push(v),
                None => return Err(format!("malformed percent-encoding at byte {i}")),
            }
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    if out.contains(&0) {
        return Err("the path contains a NUL byte (%00)".to_owned());
    }
    Ok(out)
}

#[cfg(unix)]
fn to_path(host: &str, bytes: Vec<u8>) -> Result<PathBuf, String> {
    use std::os::unix::ffi::OsStringExt;
    if !host.is_empty() {
        return Err(format!("host \"{host}\" is not this machine (only localhost or none)"));
    }
    Ok(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn to_path(host: &str, bytes: Vec<u8>) -> Result<PathBuf, String> {
    let path = String::from_utf8(bytes).map_err(|_| "the path is not UTF-8".to_owned())?;
    if !host.is_empty() {
        return Ok(PathBuf::from(format!("\\\\{host}{}", path.replace('/', "\\"))));
    }
    // "/C:/dir" -> "C:/dir"
    let b = path.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        return Ok(PathBuf::from(&path[1..]));
    }
    Ok(PathBuf::from(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn accepted_forms() {
        let p = |u: &str| resource_dir_from_uri(u).unwrap();
        assert_eq!(p("file:///tmp/fmu/resources"), PathBuf::from("/tmp/fmu/resources"));
        assert_eq!(p("file:/tmp/fmu/resources/"), PathBuf::from("/tmp/fmu/resources/"));
        assert_eq!(p("file://localhost/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("FILE://LocalHost/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("file:///tmp/a%20b/%C3%A9%25"), PathBuf::from("/tmp/a b/é%"));
        assert_eq!(p("file:///tmp/x?query#frag"), PathBuf::from("/tmp/x"));
        // Non-UTF-8 bytes are fine on Unix.
        use std::os::unix::ffi::OsStrExt;
        assert_eq!(p("file:///tmp/%FF").as_os_str().as_bytes(), b"/tmp/\xff");
    }

    #[test]
    fn rejected_forms() {
        for uri in [
            "http://example.org/resources",
            "/tmp/resources",
            "tmp/resources",
            "file:relative/dir",
            "file://",
            "file:///tmp/%zz",
            "file:///tmp/%4",
            "file:///tmp/%00x",
        ] {
            assert!(resource_dir_from_uri(uri).is_err(), "{uri} must be rejected");
        }
        #[cfg(unix)]
        assert!(resource_dir_from_uri("file://server/share").unwrap_err().contains("server"));
    }
}
