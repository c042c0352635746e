#include "racs_test.h"

#include <stdio.h>
#include <unistd.h>

const char *racs_test_shared_path(const char *rel, char *buf, size_t size)
{
    const char *root = getenv("RACS_SOURCE_DIR");
    if (!root) root = ".";
    int n = snprintf(buf, size, "%s/../shared/%s", root, rel);
    if (n < 0 || (size_t)n >= size) return NULL;
    if (access(buf, R_OK) != 0) {
        fprintf(stderr, "shared test data missing: %s (the project expects ../shared beside its root)\n", buf);
        return NULL;
    }
    return buf;
}
