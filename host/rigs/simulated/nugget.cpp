// nugget.cpp - the nugget supply: appendix H masses, dented icospheres or cut
// boxes, their column raster.
#include "rigs/simulated/nugget.h"
#include "rigs/simulated/mesh.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace racs {
namespace sim {

static const double kPi = 3.14159265358979323846;
static const double kSiliconGPerMm3 = 2.33e-3;   // 2.33 g/cm^3

namespace {

struct Rng {
    std::mt19937_64 g;
    explicit Rng(uint64_t s) : g(s) {}
    double u(double a = 0, double b = 1) { return std::uniform_real_distribution<double>(a, b)(g); }
};

// Appendix H masses. Classes >= 10 g by frequency, log-uniform inside a class;
// "< 10 g" (3 kg of the charge, taken as ~600 nuggets of ~5 g) for bulk fills.
double draw_mass(Rng &r, Supply kind)
{
    static const double lo[6] = {2, 10, 20, 50, 150, 312}, hi[6] = {10, 20, 50, 150, 300, 548};
    static const double f[6] = {600, 215, 390, 373, 38, 8};
    int first = 0, last = 5;
    if (kind == Supply::bulk_small) first = 0, last = 1;
    if (kind == Supply::wall) first = 1;
    if (kind == Supply::crown) first = 3;
    double tot = 0;
    for (int i = first; i <= last; i++) tot += f[i];
    double u = r.u(0, tot);
    int c = last;
    for (int i = first; i <= last; i++) {
        if (u < f[i]) { c = i; break; }
        u -= f[i];
    }
    return std::exp(r.u(std::log(lo[c]), std::log(hi[c])));
}

// Icosphere, one subdivision: 42 vertices, 80 outward triangles.
void icosphere(std::vector<Vec3> &v, std::vector<int> &t)
{
    const double p = (1 + std::sqrt(5.0)) / 2;
    v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
         {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
    const int f[60] = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                       3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    std::map<std::pair<int, int>, int> mid;
    auto middle = [&](int a, int b) {
        auto k = std::make_pair(std::min(a, b), std::max(a, b));
        auto it = mid.find(k);
        if (it != mid.end()) return it->second;
        v.push_back({(v[a].x + v[b].x) / 2, (v[a].y + v[b].y) / 2, (v[a].z + v[b].z) / 2});
        return mid[k] = int(v.size()) - 1;
    };
    t.clear();
    for (int i = 0; i < 20; i++) {
        const int a = f[3 * i], b = f[3 * i + 1], c = f[3 * i + 2];
        const int ab = middle(a, b), bc = middle(b, c), ca = middle(c, a);
        const int nt[12] = {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca};
        t.insert(t.end(), nt, nt + 12);
    }
    for (Vec3 &q : v) {
        const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
        q = {q.x / n, q.y / n, q.z / n};
    }
}

// A fracture chunk: the box of half-axes ax cut by 4-8 random planes, each at
// 65-95 % of the box's reach in its direction (a corner, an edge or a slab
// off). Flat faces meeting at sharp edges, some pairs near-parallel, none
// curved: what a crushed rod breaks into. (Not the hull of random points on
// the ellipsoid: that is inscribed in it, a coarser version of the dented
// shape's hull, which is already the hull of 42 points near it.)
void cut_box(Rng &r, const double ax[3], std::vector<Vec3> *v, std::vector<int> *tri)
{
    // The solid is the intersection of half-spaces n.x <= d (d > 0), found as
    // the polar dual: each face of the hull of the points n / d is a vertex.
    std::vector<Vec3> dual;
    for (int i = 0; i < 3; i++)
        for (int s : {-1, 1}) {
            double p[3] = {0, 0, 0};
            p[i] = s / ax[i];
            dual.push_back({p[0], p[1], p[2]});
        }
    const int cuts = std::min(8, int(r.u(4, 9)));
    for (int c = 0; c < cuts; c++) {
        // a uniform direction (Archimedes: z uniform in [-1, 1])
        const double z = r.u(-1, 1), phi = r.u(0, 2 * kPi), rho = std::sqrt(1 - z * z);
        const double q[3] = {rho * std::cos(phi), rho * std::sin(phi), z};
        const double reach = ax[0] * std::fabs(q[0]) + ax[1] * std::fabs(q[1]) + ax[2] * std::fabs(q[2]);
        const double d = r.u(0.65, 0.95) * reach;
        dual.push_back({q[0] / d, q[1] / d, q[2] / d});
    }
    std::vector<Vec3> dv, corners;
    std::vector<int> dt;
    convex_hull(dual, &dv, &dt);
    for (size_t t = 0; t < dt.size(); t += 3) {
        const Vec3 &a = dv[size_t(dt[t])], &b = dv[size_t(dt[t + 1])], &c = dv[size_t(dt[t + 2])];
        const Vec3 u{b.x - a.x, b.y - a.y, b.z - a.z}, w{c.x - a.x, c.y - a.y, c.z - a.z};
        const Vec3 m{u.y * w.z - u.z * w.y, u.z * w.x - u.x * w.z, u.x * w.y - u.y * w.x};
        const double h = m.x * a.x + m.y * a.y + m.z * a.z;   // the face's plane m.p = h, h > 0 (outward)
        if (h <= 0) continue;
        const Vec3 x{m.x / h, m.y / h, m.z / h};
        // a face of several triangles gives the same corner once per triangle
        bool seen = false;
        for (const Vec3 &e : corners) seen = seen || std::fabs(e.x - x.x) + std::fabs(e.y - x.y) + std::fabs(e.z - x.z) < 1e-6;
        if (!seen) corners.push_back(x);
    }
    convex_hull(corners, v, tri);
}

}  // namespace

const char *shape_name(NuggetShape s) { return s == NuggetShape::angular ? "angular" : "dented"; }

const char *origin_name(Origin o)
{
    static const char *const names[kOrigins] = {"placed", "discarded", "bed", "center", "ring", "pour"};
    const int i = int(o);
    return i >= 0 && i < kOrigins ? names[i] : "pour";
}

bool parse_nugget_shape(const std::string &name, NuggetShape *out)
{
    for (NuggetShape s : {NuggetShape::dented, NuggetShape::angular})
        if (name == shape_name(s)) return *out = s, true;
    return false;
}

Nugget make_nugget(uint64_t seed, uint64_t id, Supply kind, NuggetShape shape)
{
    Rng r(seed * 0x9E3779B97F4A7C15ULL + id * 1000003ULL + uint64_t(kind) * 7919ULL);
    Nugget n;
    n.id = id;
    n.mass_g = draw_mass(r, kind);
    if (shape == NuggetShape::angular) {
        const double ax[3] = {1, r.u(0.6, 1.0), r.u(0.4, 0.8)};
        cut_box(r, ax, &n.v, &n.tri);
    } else {
        icosphere(n.v, n.tri);
        const double ax[3] = {1, r.u(0.6, 1.0), r.u(0.4, 0.8)};
        // Dents on the subdivision vertices make the solid non-convex (chipped, lumpy nuggets).
        for (size_t i = 0; i < n.v.size(); i++) {
            const double k = i < 12 ? r.u(0.92, 1.08) : r.u(0.68, 1.08);
            n.v[i] = {n.v[i].x * ax[0] * k, n.v[i].y * ax[1] * k, n.v[i].z * ax[2] * k};
        }
    }
    // Random orientation (uniform unit quaternion): the gripper takes the nugget as it lies.
    const double u1 = r.u(), u2 = r.u(0, 2 * kPi), u3 = r.u(0, 2 * kPi);
    const double a = std::sqrt(1 - u1) * std::sin(u2), b = std::sqrt(1 - u1) * std::cos(u2),
                 c = std::sqrt(u1) * std::sin(u3), d = std::sqrt(u1) * std::cos(u3);
    const double R[9] = {1 - 2 * (b * b + c * c), 2 * (a * b - c * d), 2 * (a * c + b * d),
                         2 * (a * b + c * d), 1 - 2 * (a * a + c * c), 2 * (b * c - a * d),
                         2 * (a * c - b * d), 2 * (b * c + a * d), 1 - 2 * (a * a + b * b)};
    for (Vec3 &q : n.v)
        q = {R[0] * q.x + R[1] * q.y + R[2] * q.z, R[3] * q.x + R[4] * q.y + R[5] * q.z, R[6] * q.x + R[7] * q.y + R[8] * q.z};
    double vol = mesh_volume(n.v, n.tri);
    if (vol < 0) {
        for (size_t i = 0; i < n.tri.size(); i += 3) std::swap(n.tri[i + 1], n.tri[i + 2]);
        vol = -vol;
    }
    double k = std::cbrt(n.mass_g / kSiliconGPerMm3 / vol);
    double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    for (const Vec3 &q : n.v) {
        const double p[3] = {q.x, q.y, q.z};
        for (int i = 0; i < 3; i++) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
    }
    const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    if (ext * k > kNuggetMaxSizeMm) k = kNuggetMaxSizeMm / ext;   // the heaviest class is capped by the gripper
    // TCP: the suction cup on the top, above the centre of the outline.
    const double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
    for (Vec3 &q : n.v) q = {(q.x - cx) * k, (q.y - cy) * k, (q.z - hi[2]) * k};
    n.volume_mm3 = vol * k * k * k;
    n.mass_g = n.volume_mm3 * kSiliconGPerMm3;
    n.size_mm = ext * k;
    return n;
}

Raster rasterize(const Nugget &n, double yaw, double cell)
{
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    std::vector<Vec3> v(n.v.size());
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (size_t i = 0; i < v.size(); i++) {
        v[i] = {cs * n.v[i].x - sn * n.v[i].y, sn * n.v[i].x + cs * n.v[i].y, n.v[i].z};
        x0 = std::min(x0, v[i].x), x1 = std::max(x1, v[i].x), y0 = std::min(y0, v[i].y), y1 = std::max(y1, v[i].y);
    }
    Raster r;
    r.cell = cell;
    r.x0 = std::floor(x0 / cell) * cell;
    r.y0 = std::floor(y0 / cell) * cell;
    r.cols = int(std::ceil((x1 - r.x0) / cell)) + 1;
    r.rows = int(std::ceil((y1 - r.y0) / cell)) + 1;
    r.lo.assign(size_t(r.cols) * r.rows, NAN);
    r.hi.assign(r.lo.size(), NAN);
    raster_triangles(v, n.tri, r.x0, r.y0, 0, 0, cell, r.cols, r.rows, r.lo.data(), r.hi.data());
    double m = 0, mx = 0, my = 0;
    for (int j = 0; j < r.rows; j++)
        for (int i = 0; i < r.cols; i++) {
            const size_t k = size_t(j) * r.cols + i;
            if (std::isnan(r.lo[k])) continue;
            const double h = r.hi[k] - r.lo[k];
            m += h, mx += h * (r.x0 + i * cell), my += h * (r.y0 + j * cell);
        }
    if (m > 0) r.com_x = mx / m, r.com_y = my / m;
    return r;
}

}  // namespace sim
}  // namespace racs
