#!/usr/bin/env python3
"""Audit the FMU binaries that scripts/binaries builds.

Usage: scripts/inspect_binaries.py OUT_DIR [PLATFORM ...]

PLATFORM is any of linux64, aarch64-linux, win64, darwin64 (default: those named in
$DCT_PLATFORMS, else all four). Reads the ELF, PE and Mach-O headers itself (Python stdlib
only) and checks for every binary: the architecture, no debug info and no local symbol
table, exactly the 34 FMI 2.0 co-simulation functions exported and nothing else, only
system libraries as dependencies; on Linux the newest GLIBC_x.y symbol version (<= 2.17);
on Windows no MinGW runtime DLLs; on macOS one universal file with an x86_64 (macOS >= 10.12)
and an arm64 (macOS >= 11.0) slice, only libSystem, a relative install name and a valid
ad-hoc code signature on the arm64 slice. Prints a table; exits 1 on any failure.
"""

from __future__ import annotations

import hashlib
import os
import re
import struct
import sys
from dataclasses import dataclass, field
from pathlib import Path

# fmi2FunctionTypes.h: the common functions and those of Co-Simulation (FMI 2.0.x).
FMI2_CS_FUNCTIONS = frozenset(
    [
        "fmi2GetTypesPlatform",
        "fmi2GetVersion",
        "fmi2SetDebugLogging",
        "fmi2Instantiate",
        "fmi2FreeInstance",
        "fmi2SetupExperiment",
        "fmi2EnterInitializationMode",
        "fmi2ExitInitializationMode",
        "fmi2Terminate",
        "fmi2Reset",
        "fmi2GetReal",
        "fmi2GetInteger",
        "fmi2GetBoolean",
        "fmi2GetString",
        "fmi2SetReal",
        "fmi2SetInteger",
        "fmi2SetBoolean",
        "fmi2SetString",
        "fmi2GetFMUstate",
        "fmi2SetFMUstate",
        "fmi2FreeFMUstate",
        "fmi2SerializedFMUstateSize",
        "fmi2SerializeFMUstate",
        "fmi2DeSerializeFMUstate",
        "fmi2GetDirectionalDerivative",
        "fmi2SetRealInputDerivatives",
        "fmi2GetRealOutputDerivatives",
        "fmi2DoStep",
        "fmi2CancelStep",
        "fmi2GetStatus",
        "fmi2GetRealStatus",
        "fmi2GetIntegerStatus",
        "fmi2GetBooleanStatus",
        "fmi2GetStringStatus",
    ]
)
assert len(FMI2_CS_FUNCTIONS) == 34

PLATFORMS = {
    "linux64": "linux64/dct_fmu.so",
    "aarch64-linux": "aarch64-linux/dct_fmu.so",
    "win64": "win64/dct_fmu.dll",
    "darwin64": "darwin64/dct_fmu.dylib",
}

MAX_GLIBC = (2, 17)
LINUX_SYSTEM_LIBS = re.compile(
    r"(libc\.so\.6|libm\.so\.6|libdl\.so\.2|libpthread\.so\.0|librt\.so\.1"
    r"|ld-linux-x86-64\.so\.2|ld-linux-aarch64\.so\.1)"
)
WINDOWS_SYSTEM_DLLS = re.compile(
    r"(kernel32|kernelbase|ntdll|advapi32|bcrypt|bcryptprimitives|userenv|ws2_32|user32"
    r"|shell32|ole32|oleaut32|dbghelp|synchronization|msvcrt|ucrtbase|api-ms-win-[a-z0-9-]+)"
    r"\.dll",
    re.IGNORECASE,
)
MACOS_SYSTEM_LIBS = {"/usr/lib/libSystem.B.dylib"}
# (CPU type, wanted minimum macOS) per slice.
MACHO_SLICES = {"x86_64": (0x01000007, (10, 12)), "arm64": (0x0100000C, (11, 0))}


@dataclass
class Report:
    """What one binary (or one Mach-O slice) is, and what is wrong with it."""

    platform: str
    arch: str = "?"
    size: int = 0
    exports: int = 0
    deps: list[str] = field(default_factory=list)
    requires: str = ""
    problems: list[str] = field(default_factory=list)

    def check_exports(self, names: set[str]) -> None:
        self.exports = len(names)
        extra = sorted(names - FMI2_CS_FUNCTIONS)
        missing = sorted(FMI2_CS_FUNCTIONS - names)
        if extra:
            shown = ", ".join(extra[:5]) + (" ..." if len(extra) > 5 else "")
            self.problems.append(f"{len(extra)} extra exports: {shown}")
        if missing:
            self.problems.append(f"missing exports: {', '.join(missing)}")


def cstr(data: bytes, offset: int) -> str:
    end = data.index(b"\0", offset)
    return data[offset:end].decode("utf-8", "replace")


# ---------------------------------------------------------------- ELF


def elf_sections(data: bytes) -> dict[str, tuple[int, int, int, int, int]]:
    """name -> (type, offset, size, link, entsize) of every section."""
    (shoff,) = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
    headers = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize) for i in range(shnum)]
    strtab_off = headers[shstrndx][4]
    return {cstr(data, strtab_off + h[0]): (h[1], h[4], h[5], h[6], h[9]) for h in headers}


def elf_dynsym_exports(data: bytes, sections: dict) -> set[str]:
    _, off, size, _, entsize = sections[".dynsym"]
    strtab_off = sections[".dynstr"][1]
    names = set()
    for pos in range(off + entsize, off + size, entsize):  # entry 0 is the null symbol
        name, info, other, shndx = struct.unpack_from("<IBBH", data, pos)
        binding, visibility = info >> 4, other & 3
        if shndx != 0 and binding in (1, 2) and visibility in (0, 3):  # defined, global/weak
            names.add(cstr(data, strtab_off + name))
    return names


def elf_needed(data: bytes, sections: dict) -> list[str]:
    _, off, size, _, _ = sections[".dynamic"]
    strtab_off = sections[".dynstr"][1]
    needed = []
    for pos in range(off, off + size, 16):
        tag, value = struct.unpack_from("<qQ", data, pos)
        if tag == 1:  # DT_NEEDED
            needed.append(cstr(data, strtab_off + value))
    return needed


def elf_glibc_versions(data: bytes, sections: dict) -> set[tuple[int, ...]]:
    """The GLIBC_x.y versions that .gnu.version_r (the version needs) names."""
    if ".gnu.version_r" not in sections:
        return set()
    _, off, _, _, _ = sections[".gnu.version_r"]
    strtab_off = sections[".dynstr"][1]
    versions, pos = set(), off
    while True:
        _, cnt, _, aux, nxt = struct.unpack_from("<HHIII", data, pos)
        apos = pos + aux
        for _ in range(cnt):
            _, _, _, name, anext = struct.unpack_from("<IHHII", data, apos)
            match = re.fullmatch(r"GLIBC_([\d.]+)", cstr(data, strtab_off + name))
            if match:
                versions.add(tuple(int(x) for x in match.group(1).split(".")))
            apos += anext
        if nxt == 0:
            return versions
        pos += nxt


def inspect_elf(platform: str, data: bytes) -> Report:
    report = Report(platform, size=len(data))
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        report.problems.append("not a 64-bit little-endian ELF file")
        return report
    (machine,) = struct.unpack_from("<H", data, 0x12)
    report.arch = {62: "x86_64", 183: "aarch64"}.get(machine, f"e_machine {machine}")
    wanted = "x86_64" if platform == "linux64" else "aarch64"
    if report.arch != wanted:
        report.problems.append(f"architecture {report.arch}, wanted {wanted}")
    sections = elf_sections(data)
    if ".symtab" in sections:
        report.problems.append("not stripped: has a .symtab")
    debug = sorted(s for s in sections if s.startswith((".debug", ".zdebug")))
    if debug:
        report.problems.append(f"debug info: {', '.join(debug)}")
    report.check_exports(elf_dynsym_exports(data, sections))
    report.deps = elf_needed(data, sections)
    foreign = [d for d in report.deps if not LINUX_SYSTEM_LIBS.fullmatch(d)]
    if foreign:
        report.problems.append(f"non-system NEEDED: {', '.join(foreign)}")
    glibc = max(elf_glibc_versions(data, sections), default=None)
    report.requires = "GLIBC_" + ".".join(map(str, glibc)) if glibc else "no glibc"
    if glibc and glibc > MAX_GLIBC:
        report.problems.append(f"needs {report.requires} > GLIBC_2.17")
    return report


# ---------------------------------------------------------------- PE


@dataclass
class Pe:
    data: bytes
    sections: list[tuple[str, int, int, int, int]]  # name, vaddr, vsize, raw offset, raw size
    directories: list[tuple[int, int]]  # (rva, size) per data directory

    def offset(self, rva: int) -> int:
        for _, vaddr, vsize, raw, rawsize in self.sections:
            if vaddr <= rva < vaddr + max(vsize, rawsize):
                return raw + rva - vaddr
        raise ValueError(f"RVA {rva:#x} is in no section")

    def string(self, rva: int) -> str:
        return cstr(self.data, self.offset(rva))


def parse_pe(data: bytes) -> tuple[Pe, int, int]:
    """The PE file, its machine and the pointer to its COFF symbol table."""
    (pe_off,) = struct.unpack_from("<I", data, 0x3C)
    if data[pe_off : pe_off + 4] != b"PE\0\0":
        raise ValueError("no PE signature")
    machine, nsections, _, symptr, _, optsize, _ = struct.unpack_from("<HHIIIHH", data, pe_off + 4)
    opt = pe_off + 24
    (magic,) = struct.unpack_from("<H", data, opt)
    if magic != 0x20B:
        raise ValueError("not PE32+")
    (ndirs,) = struct.unpack_from("<I", data, opt + 108)
    directories = [struct.unpack_from("<II", data, opt + 112 + 8 * i) for i in range(ndirs)]
    sections = []
    for i in range(nsections):
        raw = struct.unpack_from("<8sIIII", data, opt + optsize + 40 * i)
        sections.append((raw[0].rstrip(b"\0").decode(), raw[2], raw[1], raw[4], raw[3]))
    return Pe(data, sections, directories), machine, symptr


def pe_exports(pe: Pe) -> set[str]:
    rva, size = pe.directories[0]
    if size == 0:
        return set()
    off = pe.offset(rva)
    nnames, _, names_rva = struct.unpack_from("<III", pe.data, off + 24)
    names_off = pe.offset(names_rva) if nnames else 0
    return {pe.string(struct.unpack_from("<I", pe.data, names_off + 4 * i)[0]) for i in range(nnames)}


def pe_imports(pe: Pe) -> list[str]:
    dlls = []
    for index, entry_size, name_field in (
        (1, 20, 12),
        (13, 32, 4),
    ):  # imports, delay imports
        if len(pe.directories) <= index or pe.directories[index][1] == 0:
            continue
        pos = pe.offset(pe.directories[index][0])
        while True:
            (name_rva,) = struct.unpack_from("<I", pe.data, pos + name_field)
            if name_rva == 0:
                break
            dlls.append(pe.string(name_rva))
            pos += entry_size
    return dlls


def pe_debug_entries(pe: Pe) -> list[int]:
    """The types of the debug directory's entries (2 = CodeView: a PDB path)."""
    if len(pe.directories) <= 6 or pe.directories[6][1] == 0:
        return []
    rva, size = pe.directories[6]
    off = pe.offset(rva)
    return [struct.unpack_from("<I", pe.data, off + i + 12)[0] for i in range(0, size, 28)]


def inspect_pe(platform: str, data: bytes) -> Report:
    report = Report(platform, size=len(data))
    try:
        pe, machine, symptr = parse_pe(data)
    except (ValueError, struct.error) as err:
        report.problems.append(f"not a PE32+ DLL: {err}")
        return report
    report.arch = {0x8664: "x86_64", 0xAA64: "aarch64"}.get(machine, f"machine {machine:#x}")
    if report.arch != "x86_64":
        report.problems.append(f"architecture {report.arch}, wanted x86_64")
    if symptr:
        report.problems.append("not stripped: has a COFF symbol table")
    debug = [s[0] for s in pe.sections if s[0].startswith((".debug", "/"))]
    if debug or 2 in pe_debug_entries(pe):
        report.problems.append(f"debug info: {', '.join(debug) or 'CodeView (PDB) entry'}")
    report.check_exports(pe_exports(pe))
    report.deps = pe_imports(pe)
    foreign = [d for d in report.deps if not WINDOWS_SYSTEM_DLLS.fullmatch(d)]
    if foreign:
        report.problems.append(f"non-system DLLs: {', '.join(foreign)}")
    crt = "UCRT" if any(d.lower().startswith("api-ms-win-crt") for d in report.deps) else "msvcrt"
    report.requires = f"{crt}, PE time stamp {struct.unpack_from('<I', data, pe_stamp_offset(data))[0]:#x}"
    return report


def pe_stamp_offset(data: bytes) -> int:
    return struct.unpack_from("<I", data, 0x3C)[0] + 8


# ---------------------------------------------------------------- Mach-O

LC_SYMTAB, LC_DYSYMTAB, LC_LOAD_DYLIB, LC_ID_DYLIB = 0x2, 0xB, 0xC, 0xD
LC_SEGMENT_64, LC_CODE_SIGNATURE, LC_VERSION_MIN_MACOSX, LC_BUILD_VERSION = (
    0x19,
    0x1D,
    0x24,
    0x32,
)
LC_LOAD_WEAK_DYLIB, LC_REEXPORT_DYLIB, LC_LAZY_LOAD_DYLIB = 0x80000018, 0x8000001F, 0x20
LC_LOAD_UPWARD_DYLIB, LC_DYLD_INFO_ONLY, LC_DYLD_EXPORTS_TRIE = (
    0x80000023,
    0x80000022,
    0x80000033,
)
DYLIB_LOADS = {
    LC_LOAD_DYLIB,
    LC_LOAD_WEAK_DYLIB,
    LC_REEXPORT_DYLIB,
    LC_LAZY_LOAD_DYLIB,
    LC_LOAD_UPWARD_DYLIB,
}


def fat_slices(data: bytes) -> list[tuple[int, int, int]]:
    """(cputype, offset, size) of each slice of a universal file (fat_arch, 32-bit offsets)."""
    magic, count = struct.unpack_from(">II", data, 0)
    if magic != 0xCAFEBABE:
        raise ValueError("not a universal (fat) Mach-O file")
    return [
        (cpu, off, size)
        for cpu, _, off, size, _ in (struct.unpack_from(">iiIII", data, 8 + 20 * i) for i in range(count))
    ]


def load_commands(s: bytes) -> list[tuple[int, int]]:
    """(cmd, offset) of each load command of a thin 64-bit Mach-O."""
    (ncmds,) = struct.unpack_from("<I", s, 16)
    commands, pos = [], 32
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", s, pos)
        commands.append((cmd, pos))
        pos += size
    return commands


def uleb(data: bytes, pos: int) -> tuple[int, int]:
    value, shift = 0, 0
    while True:
        byte = data[pos]
        pos += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, pos


def trie_names(trie: bytes) -> set[str]:
    """Every symbol name in a dyld export trie."""
    names, stack = set(), [(0, b"")]
    while stack:
        node, prefix = stack.pop()
        terminal, pos = uleb(trie, node)
        if terminal:
            names.add(prefix.decode())
        pos += terminal
        children = trie[pos]
        pos += 1
        for _ in range(children):
            end = trie.index(b"\0", pos)
            label = trie[pos:end]
            child, pos = uleb(trie, end + 1)
            stack.append((child, prefix + label))
    return names


def version(packed: int) -> tuple[int, int]:
    return packed >> 16, (packed >> 8) & 0xFF


def macho_symbols(s: bytes, off: int) -> tuple[set[str], int, int]:
    """External defined symbols, local symbols and debug (stab) entries of the symbol table."""
    symoff, nsyms, stroff, _ = struct.unpack_from("<IIII", s, off + 8)
    external, local, stabs = set(), 0, 0
    for i in range(nsyms):
        strx, ntype, _, _, _ = struct.unpack_from("<IBBHQ", s, symoff + 16 * i)
        if ntype & 0xE0:
            stabs += 1
        elif ntype & 0x0E == 0x0E and ntype & 0x01:  # N_SECT | N_EXT
            external.add(cstr(s, stroff + strx))
        elif ntype & 0x0E == 0x0E:
            local += 1
    return external, local, stabs


def code_signature_problem(s: bytes, off: int) -> str | None:
    """None when the code directory is ad hoc and its SHA-256 page hashes match the slice."""
    dataoff, _ = struct.unpack_from("<II", s, off + 8)
    magic, _, count = struct.unpack_from(">III", s, dataoff)
    if magic != 0xFADE0CC0:
        return "code signature is no embedded signature SuperBlob"
    for i in range(count):
        slot, blob = struct.unpack_from(">II", s, dataoff + 12 + 8 * i)
        cd = dataoff + blob
        if slot != 0 or struct.unpack_from(">I", s, cd)[0] != 0xFADE0C02:
            continue
        _, _, _, flags, hash_off, _, _, ncode, limit = struct.unpack_from(">9I", s, cd)
        hash_size, hash_type, _, page_log = struct.unpack_from(">BBBB", s, cd + 36)
        if hash_type != 2 or hash_size != 32:
            return f"code directory hash type {hash_type}, wanted SHA-256"
        if not flags & 0x2:
            return "code signature is not ad hoc"
        page = 1 << page_log
        for n in range(ncode):
            stored = s[cd + hash_off + 32 * n : cd + hash_off + 32 * (n + 1)]
            if hashlib.sha256(s[n * page : min((n + 1) * page, limit)]).digest() != stored:
                return f"code signature page {n} hash mismatch (modified after signing)"
        return None
    return "code signature has no code directory"


@dataclass
class Slice:
    """What the load commands of one thin Mach-O say."""

    install_name: str = ""
    deps: list[str] = field(default_factory=list)
    minos: tuple[int, int] | None = None
    sdk: tuple[int, int] | None = None
    trie: set[str] = field(default_factory=set)
    symtab: set[str] = field(default_factory=set)
    problems: list[str] = field(default_factory=list)
    signed: bool = False


def read_slice(s: bytes) -> Slice:
    info = Slice()
    for cmd, off in load_commands(s):
        if cmd == LC_ID_DYLIB:
            info.install_name = cstr(s, off + struct.unpack_from("<I", s, off + 8)[0])
        elif cmd in DYLIB_LOADS:
            info.deps.append(cstr(s, off + struct.unpack_from("<I", s, off + 8)[0]))
        elif cmd == LC_BUILD_VERSION:
            _, minos, sdk = struct.unpack_from("<III", s, off + 8)
            info.minos, info.sdk = version(minos), version(sdk)
        elif cmd == LC_VERSION_MIN_MACOSX:
            minos, sdk = struct.unpack_from("<II", s, off + 8)
            info.minos, info.sdk = version(minos), version(sdk)
        elif cmd in (LC_DYLD_INFO_ONLY, LC_DYLD_EXPORTS_TRIE):
            trie_off, trie_size = struct.unpack_from("<II", s, off + (40 if cmd == LC_DYLD_INFO_ONLY else 8))
            info.trie |= trie_names(s[trie_off : trie_off + trie_size]) if trie_size else set()
        elif cmd == LC_SYMTAB:
            info.symtab, local, stabs = macho_symbols(s, off)
            if local or stabs:
                info.problems.append(f"not stripped: {local} local symbols, {stabs} debug entries")
        elif cmd == LC_SEGMENT_64 and s[off + 8 : off + 24].rstrip(b"\0") == b"__DWARF":
            info.problems.append("debug info: __DWARF segment")
        elif cmd == LC_CODE_SIGNATURE:
            info.signed = True
            problem = code_signature_problem(s, off)
            if problem:
                info.problems.append(problem)
    if info.trie != info.symtab:
        info.problems.append("the export trie and the external defined symbols differ")
    return info


def inspect_slice(arch: str, s: bytes) -> Report:
    report = Report("darwin64", arch=arch, size=len(s))
    if struct.unpack_from("<II", s, 0) != (0xFEEDFACF, MACHO_SLICES[arch][0]):
        report.problems.append("slice is no 64-bit Mach-O of its CPU type")
        return report
    if struct.unpack_from("<I", s, 12)[0] != 6:
        report.problems.append("slice is no dylib (MH_DYLIB)")
    info = read_slice(s)
    report.problems += info.problems
    report.check_exports({n.removeprefix("_") for n in info.trie | info.symtab})
    report.deps = info.deps
    foreign = [d for d in info.deps if d not in MACOS_SYSTEM_LIBS]
    if foreign:
        report.problems.append(f"non-system dylibs: {', '.join(foreign)}")
    if not info.install_name or info.install_name.startswith("/"):
        report.problems.append(f"install name {info.install_name!r} is not @rpath/... or similar")
    wanted = MACHO_SLICES[arch][1]
    shown = ".".join(map(str, info.minos)) if info.minos else "?"
    report.requires = f"macOS {shown} (SDK {'.'.join(map(str, info.sdk or ()))}), id {info.install_name}"
    if info.minos != wanted:
        report.problems.append(f"minimum macOS {shown}, wanted {'.'.join(map(str, wanted))}")
    if arch == "arm64" and not info.signed:
        report.problems.append("arm64 slice has no LC_CODE_SIGNATURE (macOS refuses to load it)")
    report.requires += ", signed ad hoc" if info.signed and not info.problems else ""
    return report


def inspect_macho(platform: str, data: bytes) -> list[Report]:
    try:
        slices = fat_slices(data)
    except (ValueError, struct.error) as err:
        return [Report(platform, size=len(data), problems=[str(err)])]
    names = {cpu: arch for arch, (cpu, _) in MACHO_SLICES.items()}
    reports = [inspect_slice(names[cpu], data[off : off + size]) for cpu, off, size in slices if cpu in names]
    found = {r.arch for r in reports}
    if found != set(MACHO_SLICES) or len(slices) != len(MACHO_SLICES):
        reports.append(
            Report(
                platform,
                problems=[f"slices {sorted(found)}, wanted exactly x86_64 and arm64"],
            )
        )
    reports.insert(
        0,
        Report(platform, arch="universal", size=len(data), requires=f"{len(slices)} slices"),
    )
    return reports


# ---------------------------------------------------------------- main


def inspect(platform: str, path: Path) -> list[Report]:
    if not path.is_file():
        return [Report(platform, problems=[f"{path} missing"])]
    data = path.read_bytes()
    if platform == "win64":
        return [inspect_pe(platform, data)]
    if platform == "darwin64":
        return inspect_macho(platform, data)
    return [inspect_elf(platform, data)]


def short_deps(deps: list[str]) -> str:
    names = [Path(d).name for d in deps]
    return (
        ", ".join(names)
        if len(", ".join(names)) <= 60
        else f"{len(names)}: " + ", ".join(sorted({re.sub(r"-l\d.*", "-*", n.lower()) for n in names}))
    )


def print_table(reports: list[Report]) -> None:
    header = f"{'platform':<14} {'arch':<10} {'size':>9} {'exports':>7}  {'result':<6} dependencies / requires"
    print(header)
    print("-" * len(header))
    for r in reports:
        result = "FAIL" if r.problems else "ok"
        print(f"{r.platform:<14} {r.arch:<10} {r.size:>9} {r.exports:>7}  {result:<6} {short_deps(r.deps)}")
        if r.requires:
            print(f"{'':<50}{r.requires}")
        for problem in r.problems:
            print(f"{'':<14} ! {problem}")


def main(argv: list[str]) -> int:
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    out = Path(argv[1])
    platforms = argv[2:] or os.environ.get("DCT_PLATFORMS", " ".join(PLATFORMS)).split()
    unknown = [p for p in platforms if p not in PLATFORMS]
    if unknown:
        print(
            f"inspect_binaries: unknown platform(s) {unknown}; known: {list(PLATFORMS)}",
            file=sys.stderr,
        )
        return 2
    reports = [r for p in platforms for r in inspect(p, out / PLATFORMS[p])]
    print_table(reports)
    failed = sum(1 for r in reports if r.problems)
    print(f"\n{len(platforms)} binaries inspected, {failed} failures")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
