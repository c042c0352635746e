/*
 * racs/common.h - what every libracs module shares: export macro, status
 * codes, version.
 *
 * Conventions (docs/conventions.md): every function that can fail returns a
 * racs_status, 0 on success and a negative code otherwise; racs_strerror()
 * turns any code into a static English sentence. The library keeps no global
 * mutable state, so every call is re-entrant and handles may be used from
 * different threads as long as one handle is used by one thread at a time.
 */
#ifndef RACS_COMMON_H
#define RACS_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Only symbols marked RACS_API leave the shared library (-fvisibility=hidden). */
#if defined(_WIN32)
#  if defined(RACS_BUILDING_LIBRARY)
#    define RACS_API __declspec(dllexport)
#  else
#    define RACS_API
#  endif
#elif defined(__GNUC__) && defined(RACS_BUILDING_LIBRARY)
#  define RACS_API __attribute__((visibility("default")))
#else
#  define RACS_API
#endif

/* ---- version: the single source of truth; CMake and Python read it here ---- */
#define RACS_VERSION_MAJOR 0
#define RACS_VERSION_MINOR 1
#define RACS_VERSION_PATCH 0
#define RACS_VERSION_STRING "0.1.0"
/* MAJOR*10000 + MINOR*100 + PATCH, comparable with < and >. */
#define RACS_VERSION_NUMBER (RACS_VERSION_MAJOR * 10000L + RACS_VERSION_MINOR * 100L + RACS_VERSION_PATCH)

/* The version of the library actually linked (compare with RACS_VERSION_NUMBER
 * to detect a header/library mismatch). */
RACS_API long racs_version_number(void);
RACS_API const char *racs_version_string(void);

/* ---- status codes ---- */
typedef enum racs_status {
    RACS_OK = 0,
    RACS_EINVAL = -1,       /* an argument is invalid: null pointer, zero size, bad enum */
    RACS_ENOMEM = -2,       /* allocation failed (only create functions allocate) */
    RACS_ERANGE = -3,       /* a value lies outside its allowed range */
    RACS_ESIZE = -4,        /* sizes, strides or shapes do not match */
    RACS_EDEGENERATE = -5,  /* geometry is singular or degenerate (collinear, parallel, ...) */
    RACS_ENOTFOUND = -6,    /* nothing was found (no peak, no fit, no placement) */
    RACS_EIO = -7,          /* an operating-system I/O call failed */
    RACS_EFORMAT = -8,      /* input data or a file is malformed */
    RACS_ECRC = -9,         /* a checksum did not match */
    RACS_ENOSPACE = -10,    /* the caller's buffer is too small */
    RACS_ENOTSUP = -11,     /* the operation or option is not supported */
    RACS_ESTATE = -12,      /* the call is not allowed in the object's current state */
    RACS_ENONFINITE = -13,  /* an input contains NaN or infinity where a number is required */
    RACS_EAGAIN = -14,      /* not complete yet: call again with more input */
    RACS_STATUS_MIN_ = -14  /* the most negative defined code (for tests and bindings) */
} racs_status;

/* A static, never-NULL English description of a status code. Unknown codes
 * give "unknown error". */
RACS_API const char *racs_strerror(int status);

/* The symbolic name of a status code ("RACS_EINVAL"), or "RACS_UNKNOWN". */
RACS_API const char *racs_status_name(int status);

#ifdef __cplusplus
}
#endif
#endif /* RACS_COMMON_H */
