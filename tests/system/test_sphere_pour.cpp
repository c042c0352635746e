// system.sphere_pour: the engine's validation (rigs/simulated/sphere_pour.h)
// with the charge's own engine settings: 400 equal 10 mm spheres poured into
// a 80 mm cylinder over a rough floor. Granular physics' references for the
// packing fraction away from the walls, the floor and the surface: frictional
// spheres between random loose and random close packing (0.55-0.64),
// frictionless ones near random close packing, 0.64 (docs/demo.md,
// "Validation"); touching spheres no deeper in each other than the solver's
// tolerance; the same seed gives the same pile to the bit.
#include "host_check.h"
#include "rigs/simulated/sphere_pour.h"

#include <cstdio>

using namespace racs;

int main()
{
    sim::SpherePourConfig c;
    c.spheres = 400;
    c.cylinder_radius_mm = 40;
    c.friction = 0.5;
    const sim::SpherePourResult f = sim::pour_spheres(c);
    printf("sphere_pour: mu 0.5: packing %.4f, overlap %.3f %% of d, top %.1f mm, %d of %d asleep\n", f.packing_fraction,
           f.overlap_pct, f.top_mm, f.asleep, c.spheres);
    CHECK_MSG(f.packing_fraction >= 0.55 && f.packing_fraction <= 0.64, "frictional packing %.4f outside 0.55-0.64", f.packing_fraction);
    CHECK_MSG(f.overlap_pct < 0.3, "frictional spheres %.3f %% of d inside each other", f.overlap_pct);

    c.friction = 0;
    const sim::SpherePourResult s = sim::pour_spheres(c);
    printf("sphere_pour: mu 0: packing %.4f, overlap %.3f %% of d, top %.1f mm, %d of %d asleep\n", s.packing_fraction,
           s.overlap_pct, s.top_mm, s.asleep, c.spheres);
    // Random close packing is 0.64 (0.634-0.648 by protocol, Torquato et al.,
    // PRL 84 (2000) 2064). Bullet's frictionless spheres do not come to rest
    // (the solver's residual has no friction to damp it) and compact beyond
    // it: 0.662-0.672 measured at 400-1000 spheres. The bound is set above
    // that, under the 0.683-0.69 of the engine's former settings, so that the
    // test fails if the engine falls back; the gap to 0.66 is open (docs/demo.md).
    CHECK_MSG(s.packing_fraction >= 0.62 && s.packing_fraction <= 0.675, "frictionless packing %.4f outside 0.62-0.675", s.packing_fraction);
    CHECK_MSG(s.packing_fraction > f.packing_fraction + 0.02, "friction does not loosen the pile: %.4f vs %.4f", f.packing_fraction,
              s.packing_fraction);

    // Determinism: a smaller pour twice, the same positions to the bit.
    sim::SpherePourConfig d;
    d.spheres = 120;
    d.cylinder_radius_mm = 30;
    d.settle_s = 0.5;
    const sim::SpherePourResult a = sim::pour_spheres(d), b = sim::pour_spheres(d);
    CHECK_MSG(a.digest == b.digest && a.packing_fraction == b.packing_fraction && a.overlap_pct == b.overlap_pct,
              "two pours of seed %llu differ: %016llx vs %016llx", (unsigned long long)d.seed, (unsigned long long)a.digest,
              (unsigned long long)b.digest);
    d.seed = 2;
    CHECK(sim::pour_spheres(d).digest != a.digest);
    printf("sphere_pour: determinism: digest %016llx twice\n", (unsigned long long)a.digest);
    return check_exit("system.sphere_pour");
}
