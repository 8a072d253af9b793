/* version.h — the software version stored with every run, fit and export.
 *
 * "MAJOR.MINOR.PATCH+<git describe>", fixed when CMake configures the build.
 * It lives in one generated C file (build/generated/ats_version.c), so a new
 * commit recompiles that one file instead of every source. Never fails. */
#ifndef ATS_VERSION_H
#define ATS_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

/** Version text, static storage, never NULL. */
const char* ats_software_version(void);

#ifdef __cplusplus
}
#endif

#endif
