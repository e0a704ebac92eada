/* Test-only stand-in for bcryptprimitives.dll, which wine 8.0 lacks and Rust's std (>= 1.78)
 * imports for ProcessPrng on Windows 10 and later. Every Windows 10 has the real one: this
 * file is built next to the test programs under wine and never shipped in an FMU. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length); /* RtlGenRandom, advapi32 */

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
