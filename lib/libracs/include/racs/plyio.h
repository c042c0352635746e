/*
 * racs/plyio.h - point clouds as PLY files (host library only).
 *
 * The writer emits "element vertex N" with float (or double) x, y, z in
 * binary_little_endian or ascii format, which Open3D
 * (open3d.io.read_point_cloud), CloudCompare and MeshLab read. Points that are
 * invalid (valid[i] == 0) or non-finite are skipped, never written as NaN.
 * The reader accepts ascii, binary_little_endian and binary_big_endian files
 * whose vertex element has x, y, z of any PLY scalar type among other
 * properties (colours, normals, ...); elements after the vertices (faces) are
 * ignored, scalar-only elements before them are skipped.
 *
 * Errors: EIO, EFORMAT (malformed header or truncated data), ENOTSUP (a list
 * property before the vertices), ENOSPACE (more vertices than cap; nothing
 * written, *n_out says how many), EINVAL, ESIZE (stride < 3), ENOMEM.
 */
#ifndef RACS_PLYIO_H
#define RACS_PLYIO_H

#include "racs/common.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { RACS_PLY_BINARY = 0, RACS_PLY_ASCII = 1 };

/* Returns the number of points written, or a negative status. */
RACS_API long racs_ply_write(const char *path, const double *xyz, size_t stride, size_t n,
                             const uint8_t *valid, int format, int use_double);

/* Number of vertices in a PLY file. */
RACS_API int racs_ply_count(const char *path, size_t *n_out);

/* Read up to cap vertices' x, y, z into xyz (stride >= 3). */
RACS_API int racs_ply_read(const char *path, double *xyz, size_t stride, size_t cap,
                           size_t *n_out);

#ifdef __cplusplus
}
#endif
#endif /* RACS_PLYIO_H */
