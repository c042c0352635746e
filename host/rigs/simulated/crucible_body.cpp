#include "rigs/simulated/crucible_body.h"
#include "rigs/simulated/engine_params.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>

namespace racs {
namespace sim {

namespace {

const double kPi = 3.14159265358979323846;

// Largest distance of the profile between r0 and r1 from its chord.
double chord_gap(const std::function<double(double)> &z, double r0, double r1)
{
    const double z0 = z(r0), z1 = z(r1), dr = r1 - r0, dz = z1 - z0, len = std::hypot(dr, dz);
    double gap = 0;
    for (int i = 1; i < 16; i++) {
        const double r = r0 + dr * i / 16;
        gap = std::max(gap, std::fabs((r - r0) * dz - (z(r) - z0) * dr) / len);
    }
    return gap;
}

// Sectors of a circle of radius r whose chords stay within tol of it.
int sectors(double r, double tol) { return std::max(6, int(std::ceil(kPi / std::acos(std::max(-1.0, 1 - tol / r))))); }

}  // namespace

void build_crucible(const std::function<double(double)> &floor_z, double R, double rim, double thickness_mm, double tol_mm,
                    double margin_mm, CrucibleBody *out)
{
    const double k = kEngineUnitsPerMm, max_len = 40;
    out->pieces.clear();
    out->shape.reset(new btCompoundShape(true, 0));
    out->bottom_pieces = out->wall_pieces = 0;
    out->max_gap_mm = 0;
    btTransform I;
    I.setIdentity();
    // Rings of the bottom: from the axis outward, each as long as the chord
    // stays within tol of the profile (and at most max_len).
    std::vector<double> rings{0};
    while (rings.back() < R - 1e-9) {
        const double a = rings.back();
        double lo = a, hi = std::min(R, a + max_len);
        if (chord_gap(floor_z, a, hi) > tol_mm)
            for (int it = 0; it < 40; it++) {
                const double m = (lo + hi) / 2;
                (chord_gap(floor_z, a, m) <= tol_mm ? lo : hi) = m;
            }
        else
            lo = hi;
        rings.push_back(std::max(lo, a + 0.5));
        out->max_gap_mm = std::max(out->max_gap_mm, chord_gap(floor_z, a, std::min(R, rings.back())));
    }
    rings.back() = R;
    for (size_t i = 0; i + 1 < rings.size(); i++) {
        const double a = rings[i], b = rings[i + 1], za = floor_z(a), zb = floor_z(b);
        const double dr = b - a, dz = zb - za, len = std::hypot(dr, dz);
        const double nr = dz / len * thickness_mm, nz = -dr / len * thickness_mm;   // behind the surface
        const int n = sectors(b, tol_mm);
        for (int s = 0; s < n; s++) {
            const double t0 = 2 * kPi * s / n, t1 = 2 * kPi * (s + 1) / n;
            std::unique_ptr<btConvexHullShape> hull(new btConvexHullShape());
            for (double r : {a, b})
                for (double t : {t0, t1}) {
                    const double z = r == a ? za : zb;
                    for (int back = 0; back < 2; back++) {
                        const double rr = r + back * nr, zz = z + back * nz;
                        hull->addPoint(btVector3(btScalar(rr * std::cos(t) * k), btScalar(rr * std::sin(t) * k), btScalar(zz * k)), false);
                    }
                }
            hull->recalcLocalAabb();
            hull->setMargin(btScalar(margin_mm * k));
            out->shape->addChildShape(I, hull.get());
            out->pieces.push_back(std::move(hull));
            out->bottom_pieces++;
        }
    }
    // The wall: boxes from just below the corner's tangent to the rim, inner
    // faces tangent to the cylinder, their chords a little longer so that
    // neighbours overlap at the seams.
    const int n = sectors(R, tol_mm);
    const double z0 = floor_z(R) - 5, h = rim - z0, half_chord = R * std::tan(kPi / n) * 1.05;
    std::unique_ptr<btBoxShape> box(new btBoxShape(btVector3(btScalar(thickness_mm / 2 * k), btScalar(half_chord * k), btScalar(h / 2 * k))));
    box->setMargin(btScalar(margin_mm * k));
    for (int s = 0; s < n; s++) {
        const double t = 2 * kPi * (s + 0.5) / n, rc = R + thickness_mm / 2;
        btTransform T;
        T.setIdentity();
        T.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(t)));
        T.setOrigin(btVector3(btScalar(rc * std::cos(t) * k), btScalar(rc * std::sin(t) * k), btScalar((z0 + h / 2) * k)));
        out->shape->addChildShape(T, box.get());
        out->wall_pieces++;
    }
    out->pieces.push_back(std::move(box));
    out->max_gap_mm = std::max(out->max_gap_mm, R / std::cos(kPi / n) - R);
}

}  // namespace sim
}  // namespace racs
