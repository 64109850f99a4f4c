//! The platforms an FMU ships and the binaries built for them (scripts/binaries writes one
//! folder per platform): each recognised by its first bytes, and not older than its sources.

use std::path::{Path, PathBuf};

use crate::library::check_fresh;

/// An FMI platform folder the packager knows: its name, the binary's file extension, and how to
/// recognise a binary built for it from its first bytes.
pub struct Platform {
    pub folder: &'static str,
    pub extension: &'static str,
    pub format: fn(&[u8]) -> bool,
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
pub const PLATFORMS: &[Platform] = &[
    Platform { folder: "linux64", extension: "so", format: |b| is_elf64(b, ELF_X86_64) },
    Platform { folder: "aarch64-linux", extension: "so", format: |b| is_elf64(b, ELF_AARCH64) },
    Platform { folder: "win64", extension: "dll", format: is_pe_x86_64 },
    Platform { folder: "darwin64", extension: "dylib", format: is_universal_macho },
];

/// The platform folder of the binary this packager was built for (packaging without
/// `--binaries`: the native cdylib only).
pub fn native_platform() -> Result<&'static Platform, String> {
    let folder = match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "aarch64") => "aarch64-linux",
        ("windows", "x86_64") => "win64",
        (os, arch) => return Err(format!("no FMI 2.0 platform folder for a native {os}/{arch} build; use --binaries")),
    };
    Ok(PLATFORMS.iter().find(|p| p.folder == folder).expect("listed"))
}

/// One binary to ship: its platform and its bytes.
pub struct Binary {
    pub platform: &'static Platform,
    pub bytes: Vec<u8>,
}

/// `dir/<platform>/dct_fmu.<extension>` for every known platform folder present in `dir`
/// (what scripts/binaries writes), each checked to be built for its platform and not older
/// than the library's sources. A folder the packager does not know is an error.
pub fn read_binaries(dir: &Path, sources: &[PathBuf]) -> Result<Vec<Binary>, String> {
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

#[cfg(test)]
mod tests {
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
}
