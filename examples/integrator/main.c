/*
 * The smallest program a robot-controller integrator writes against libracs:
 * check that the header and the linked library agree, then use the library
 * with caller-owned buffers and check every status.
 *
 * Build against an installed RACS (see README.md):
 *   cmake -S . -B build -DCMAKE_PREFIX_PATH=/opt/racs && cmake --build build
 *   make -f Makefile.pkgconfig PKG_CONFIG_PATH=/opt/racs/lib/pkgconfig
 */
#include <racs/racs.h>

#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    if (racs_version_number() != RACS_VERSION_NUMBER) {
        fprintf(stderr, "libracs %s linked, but built against headers %s\n",
                racs_version_string(), RACS_VERSION_STRING);
        return EXIT_FAILURE;
    }
    printf("libracs %s\n", racs_version_string());
    return EXIT_SUCCESS;
}
