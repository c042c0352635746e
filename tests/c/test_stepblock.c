/* The step-block check: a simulated lab-NGA scan of the seven
 * 1 mm steps, rendered with noise and run through racs/peak and the ray-plane
 * triangulation, recovers the steps within 0.1 mm rms (three times better
 * than the thesis' 0.34 mm on the real block), and the NGA calibration
 * recovers b from the same scan. */
#include "racs_test.h"
#include "stepblock_sim.h"

#include <math.h>
#include <stdio.h>

START_TEST(test_lab_nga_step_block)
{
    racs_sb_config c = racs_sb_config_lab();
    racs_sb_result r;
    ck_assert_int_eq(racs_sb_run(&c, &r), 0);
    fprintf(stderr, "step block: %ld points (%ld scored), rms/point %.3f mm, rms/step %.3f mm, "
            "max step err %.3f mm, b fit %.2f mm (true %.2f)\n", r.points, r.scored,
            r.rms_point_mm, r.rms_step_mm, r.max_step_err_mm, r.b_fit_mm, c.b_mm);
    for (int k = 0; k < 7; k++) fprintf(stderr, "  step %d: %.3f mm\n", k + 1, r.step_height_mm[k]);
    ck_assert(r.scored > 5000);
    ck_assert_msg(r.rms_step_mm < 0.1, "rms per step %.3f mm", r.rms_step_mm);
    ck_assert_msg(r.rms_point_mm < 0.2, "rms per point %.3f mm", r.rms_point_mm);
    for (int k = 0; k < 7; k++) ck_assert(fabs(r.step_height_mm[k] - (k + 1)) < 0.2);
    ck_assert_msg(fabs(r.b_fit_mm - c.b_mm) < 0.01 * c.b_mm, "b %.2f", r.b_fit_mm);
}
END_TEST

START_TEST(test_step_block_detects_a_wrong_baseline)
{
    /* the same scan triangulated with a baseline 5 % off fails the 0.1 mm
     * criterion: the check is sensitive to the calibration it verifies */
    racs_sb_config c = racs_sb_config_lab();
    c.frames = 40;
    c.tri_b_mm = 1.05 * c.b_mm;
    racs_sb_result r;
    ck_assert_int_eq(racs_sb_run(&c, &r), 0);
    ck_assert_msg(r.rms_step_mm > 0.1, "rms per step %.3f mm", r.rms_step_mm);
    fprintf(stderr, "5 %% wrong b: rms/step %.3f mm, step 7 %.3f mm\n", r.rms_step_mm, r.step_height_mm[6]);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("stepblock");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_lab_nga_step_block);
    tcase_add_test(tc, test_step_block_detects_a_wrong_baseline);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
