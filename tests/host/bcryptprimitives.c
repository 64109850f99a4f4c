/* A stand-in for Windows' bcryptprimitives.dll, for running the win64 FMU binary under a Wine
 * that lacks it (Debian 12's Wine 8.0; Wine has it from 8.13 on). Rust's std (>= 1.78) imports
 * ProcessPrng from it for its random seeds (HashMap keys). Built only by the cross-platform test
 * (tests/python/test_platforms.py) and placed next to the host .exe: the application's folder
 * is searched first. Never shipped in an FMU. */
#include <windows.h>
#include <ntsecapi.h> /* RtlGenRandom = SystemFunction036 of advapi32.dll */

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T size) {
    while (size > 0) {
        ULONG chunk = size > 0x40000000 ? 0x40000000 : (ULONG)size;
        if (!RtlGenRandom(data, chunk)) return FALSE;
        data += chunk;
        size -= chunk;
    }
    return TRUE;
}
