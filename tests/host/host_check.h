// host_check.h - the smallest test harness: CHECK prints file:line and the
// failed condition, and main returns check_exit() (non-zero after a failure).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

inline int &check_failures()
{
    static int n = 0;
    return n;
}
#define CHECK(cond)                                                                          \
    do {                                                                                     \
        if (!(cond)) {                                                                       \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);         \
            check_failures()++;                                                              \
        }                                                                                    \
    } while (0)
#define CHECK_MSG(cond, ...)                                                                 \
    do {                                                                                     \
        if (!(cond)) {                                                                       \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);         \
            fprintf(stderr, __VA_ARGS__);                                                    \
            fputc('\n', stderr);                                                             \
            check_failures()++;                                                              \
        }                                                                                    \
    } while (0)
#define CHECK_THROWS(expr)                                                                   \
    do {                                                                                     \
        bool thrown_ = false;                                                                \
        try { (void)(expr); } catch (const std::exception &) { thrown_ = true; }             \
        if (!thrown_) {                                                                      \
            fprintf(stderr, "%s:%d: expected an exception from %s\n", __FILE__, __LINE__, #expr); \
            check_failures()++;                                                              \
        }                                                                                    \
    } while (0)
inline int check_exit(const char *name)
{
    if (check_failures()) fprintf(stderr, "%s: %d check(s) failed\n", name, check_failures());
    else printf("%s: all checks passed\n", name);
    return check_failures() ? EXIT_FAILURE : EXIT_SUCCESS;
}
inline std::string source_dir()
{
    const char *s = getenv("RACS_SOURCE_DIR");
    return s ? s : ".";
}
inline std::string temp_dir(const char *tag)
{
    char tmpl[256];
    snprintf(tmpl, sizeof tmpl, "/tmp/racs-%s-XXXXXX", tag);
    const char *d = mkdtemp(tmpl);
    if (!d) { perror("mkdtemp"); exit(2); }
    return d;
}
