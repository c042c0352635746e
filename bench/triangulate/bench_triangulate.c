/* bench-triangulate: points_per_s of the general ray-plane triangulation
 * with lens distortion (the table + one Newton step candidate against the
 * full-Newton and the two-pass undistort-then-intersect baselines, same
 * data, same run), and stepblock_rms_mm from the simulated step-block scan. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime(CLOCK_THREAD_CPUTIME_ID) */
#include "bench.h"
#include "stepblock_sim.h"

#include "racs/camera.h"
#include "racs/peak.h"
#include "racs/triangulate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <time.h>

enum { NPTS = 2048 };

/* CPU time of this thread: on the shared 2-core machine wall time also
 * counts the other engineers' jobs, so both are recorded. */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static double run_points(const racs_rayplane *rp, const double *plane, const double *uv,
                         double *xyz, uint8_t *valid, int reps)
{
    double t0 = racs_bench_now();
    long tot = 0;
    for (int r = 0; r < reps; r++) tot += racs_rayplane_points(rp, plane, uv, 2, NPTS, NULL, xyz, 3, valid);
    double dt = racs_bench_now() - t0;
    racs_bench_consume(xyz, sizeof(double) * 3 * NPTS);
    return tot / dt;
}

static double run_profile(const racs_rayplane *rp, const double *plane, const double *u,
                          double *xyz, uint8_t *valid, int reps)
{
    double off[3] = {-1.0, 0.0, 0.0};
    double t0 = racs_bench_now();
    long tot = 0;
    for (int r = 0; r < reps; r++)
        tot += racs_rayplane_profile(rp, plane, u, 1, NPTS, RACS_PROFILE_ROWS, 0.0, 1.0, off, xyz, 3, valid);
    double dt = racs_bench_now() - t0;
    racs_bench_consume(xyz, sizeof(double) * 3 * NPTS);
    return tot / dt;
}

static double run_two_pass(const racs_camera *cam, const double *plane, const double *uv,
                           double *xy, double *xyz, uint8_t *valid, int reps)
{
    double t0 = racs_bench_now();
    long tot = 0;
    for (int r = 0; r < reps; r++) {
        racs_camera_undistort(cam, uv, 2, NPTS, xy, 2, valid);
        tot += racs_triangulate_rayplane(plane, xy, 2, NPTS, NULL, xyz, 3, valid);
    }
    double dt = racs_bench_now() - t0;
    racs_bench_consume(xyz, sizeof(double) * 3 * NPTS);
    return tot / dt;
}

int main(int argc, char **argv)
{
    racs_bench b;
    if (racs_bench_open(&b, "triangulate", argc, argv) != 0) return 1;
    /* a 2048 x 2048 sensor, one stripe position per row, a strong lens */
    racs_camera *cam = NULL;
    if (racs_camera_create_simple(2048, 2048, 1800, 1800, 1023.5, 1023.5, -0.18, 0.06, 5e-4,
                                  -4e-4, -0.008, 0, 0, &cam) != 0)
        return 1;
    static double uv[NPTS * 2], u[NPTS], xyz[NPTS * 3], xy[NPTS * 2];
    static uint8_t valid[NPTS];
    for (int i = 0; i < NPTS; i++) {
        u[i] = 1200.0 + 80.0 * sin(i * 0.01) + 0.37 * (i % 7);
        uv[2 * i] = u[i];
        uv[2 * i + 1] = i;
    }
    double plane[4];
    racs_triangulate_model2_plane(300.0, 1.2, plane);
    racs_rayplane *fast = NULL, *exact = NULL;
    racs_rayplane_create_simple(cam, 4, 1, &fast);
    racs_rayplane_create_simple(cam, 0, 0, &exact);
    int reps = b.quick ? 2000 : 20000;
    run_points(fast, plane, uv, xyz, valid, reps / 10); /* warm up */
    double c0 = cpu_now();
    double pf = run_points(fast, plane, uv, xyz, valid, reps);
    double pf_cpu = (double)reps * NPTS / (cpu_now() - c0);
    double pp = run_profile(fast, plane, u, xyz, valid, reps);
    double pe = run_points(exact, plane, uv, xyz, valid, reps / 10);
    double p2 = run_two_pass(cam, plane, uv, xy, xyz, valid, reps / 10);
    racs_bench_record(&b, "{\"path\":\"table4+newton1\",\"api\":\"points\",\"distortion\":true,\"profile\":2048}", "points_per_s", pf, "points/s");
    racs_bench_record(&b, "{\"path\":\"table4+newton1\",\"api\":\"points\",\"distortion\":true,\"profile\":2048,\"clock\":\"thread_cpu\"}", "points_per_cpu_s", pf_cpu, "points/s");
    racs_bench_record(&b, "{\"path\":\"table4+newton1\",\"api\":\"profile_rows\",\"distortion\":true,\"profile\":2048}", "points_per_s", pp, "points/s");
    racs_bench_record(&b, "{\"path\":\"full_newton\",\"api\":\"points\",\"distortion\":true,\"baseline\":true}", "points_per_s", pe, "points/s");
    racs_bench_record(&b, "{\"path\":\"undistort_then_intersect\",\"api\":\"two_pass\",\"distortion\":true,\"baseline\":true}", "points_per_s", p2, "points/s");
    racs_bench_record(&b, "{\"candidate\":\"table4+newton1\",\"baseline\":\"full_newton\"}", "speedup", pf / pe, "1");
    racs_bench_record(&b, "{\"profiles_per_s_of\":2048}", "profiles_per_s", pf / NPTS, "profiles/s");

    /* accuracy of the fast path against the exact one on the same pixels */
    static double q[NPTS * 3];
    racs_rayplane_points(exact, plane, uv, 2, NPTS, NULL, q, 3, valid);
    racs_rayplane_points(fast, plane, uv, 2, NPTS, NULL, xyz, 3, valid);
    double worst = 0;
    for (int i = 0; i < NPTS; i++) {
        double d = fabs(xyz[3 * i + 2] - q[3 * i + 2]) / q[3 * i + 2];
        if (d > worst) worst = d;
    }
    racs_bench_record(&b, "{\"candidate\":\"table4+newton1\",\"against\":\"full_newton\"}", "max_rel_error", worst, "1");

    /* the step-block check */
    int dets[2] = {RACS_PEAK_COG, RACS_PEAK_FIR};
    for (int k = 0; k < 2; k++) {
        racs_sb_config c = racs_sb_config_lab();
        c.detector = dets[k];
        if (b.quick) c.frames = 40;
        racs_sb_result r;
        int rc = racs_sb_run(&c, &r);
        char params[160];
        snprintf(params, sizeof params, "{\"rig\":\"lab_nga_appendix_e\",\"detector\":\"%s\",\"frames\":%d}",
                 racs_peak_detector_name(dets[k]), c.frames);
        racs_bench_record(&b, params, "stepblock_rms_mm", rc ? NAN : r.rms_step_mm, "mm");
        racs_bench_record(&b, params, "stepblock_point_rms_mm", rc ? NAN : r.rms_point_mm, "mm");
        racs_bench_record(&b, params, "stepblock_b_error_mm", rc ? NAN : r.b_fit_mm - c.b_mm, "mm");
    }
    racs_rayplane_destroy(fast);
    racs_rayplane_destroy(exact);
    racs_camera_destroy(cam);
    racs_bench_close(&b);
    return 0;
}
