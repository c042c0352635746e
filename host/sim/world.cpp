#include "world.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace racs {
namespace sim {

static const double kPi = 3.14159265358979323846;
static const double kSiliconGPerMm3 = 2.33e-3;   // 2.33 g/cm^3
static const double kMaxSizeMm = 76;             // the gripper's largest nugget (§4.3.3)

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

double volume(const std::vector<Vec3> &v, const std::vector<int> &t)
{
    double s = 0;
    for (size_t i = 0; i < t.size(); i += 3) {
        const Vec3 &a = v[size_t(t[i])], &b = v[size_t(t[i + 1])], &c = v[size_t(t[i + 2])];
        s += a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
    }
    return s / 6;
}
}  // namespace

Nugget make_nugget(uint64_t seed, uint64_t id, Supply kind)
{
    Rng r(seed * 0x9E3779B97F4A7C15ULL + id * 1000003ULL + uint64_t(kind) * 7919ULL);
    Nugget n;
    n.id = id;
    n.mass_g = draw_mass(r, kind);
    icosphere(n.v, n.tri);
    const double ax[3] = {1, r.u(0.6, 1.0), r.u(0.4, 0.8)};
    // Dents on the subdivision vertices make the solid non-convex (chipped, lumpy nuggets).
    for (size_t i = 0; i < n.v.size(); i++) {
        const double k = i < 12 ? r.u(0.92, 1.08) : r.u(0.68, 1.08);
        n.v[i] = {n.v[i].x * ax[0] * k, n.v[i].y * ax[1] * k, n.v[i].z * ax[2] * k};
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
    double vol = volume(n.v, n.tri);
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
    if (ext * k > kMaxSizeMm) k = kMaxSizeMm / ext;   // the heaviest class is capped by the gripper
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
    for (size_t t = 0; t < n.tri.size(); t += 3) {
        const Vec3 &a = v[size_t(n.tri[t])], &b = v[size_t(n.tri[t + 1])], &c = v[size_t(n.tri[t + 2])];
        const double den = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
        if (std::fabs(den) < 1e-12) continue;   // a vertical facet: its edges are in the neighbours
        const int i0 = std::max(0, int(std::floor((std::min({a.x, b.x, c.x}) - r.x0) / cell))),
                  i1 = std::min(r.cols - 1, int(std::ceil((std::max({a.x, b.x, c.x}) - r.x0) / cell))),
                  j0 = std::max(0, int(std::floor((std::min({a.y, b.y, c.y}) - r.y0) / cell))),
                  j1 = std::min(r.rows - 1, int(std::ceil((std::max({a.y, b.y, c.y}) - r.y0) / cell)));
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                const double px = r.x0 + i * cell, py = r.y0 + j * cell;
                const double l1 = ((b.y - c.y) * (px - c.x) + (c.x - b.x) * (py - c.y)) / den;
                const double l2 = ((c.y - a.y) * (px - c.x) + (a.x - c.x) * (py - c.y)) / den;
                const double l3 = 1 - l1 - l2;
                if (l1 < -1e-9 || l2 < -1e-9 || l3 < -1e-9) continue;
                const float z = float(l1 * a.z + l2 * b.z + l3 * c.z);
                float &lo = r.lo[size_t(j) * r.cols + i], &hi = r.hi[size_t(j) * r.cols + i];
                if (std::isnan(lo) || z < lo) lo = z;
                if (std::isnan(hi) || z > hi) hi = z;
            }
    }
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

World::World(double diameter_in, double depth_mm, double cell_mm, double crown_mm)
    : R_(diameter_in * 25.4 / 2), depth_(depth_mm), cell_(cell_mm), slab_(10)
{
    n_ = int(std::ceil(2 * (R_ + 16) / cell_)) + 1;
    half_ = (n_ - 1) * cell_ / 2;
    h_.assign(size_t(n_) * n_, 0.f);
    for (int r = 0; r < n_; r++)
        for (int c = 0; c < n_; c++) {
            const double x = -half_ + c * cell_, y = -half_ + r * cell_;
            const double rr = std::sqrt(x * x + y * y);
            // The crucible wall (10 mm thick) up to the rim; outside it the cell floor far below.
            if (rr > R_) at(c, r) = float(rr <= R_ + 10 ? depth_ : -100.0);
        }
    zrows_ = int((depth_ + crown_mm + 50) / 2) + 1;
    section_.assign(size_t(zrows_) * n_, 0);
    slabs_.assign(size_t(zrows_ / 5) + 1, 0.0);
}

double World::height(double x, double y) const
{
    const double fc = (x + half_) / cell_, fr = (y + half_) / cell_;
    const int c = int(std::floor(fc)), r = int(std::floor(fr));
    if (c < 0 || r < 0 || c + 1 >= n_ || r + 1 >= n_) return -100;   // the cell floor around the crucible
    const double a = fc - c, b = fr - r;
    return (1 - b) * ((1 - a) * at(c, r) + a * at(c + 1, r)) + b * ((1 - a) * at(c, r + 1) + a * at(c + 1, r + 1));
}

PlaceResult World::place(const Nugget &n, double yaw, double x, double y, double z)
{
    const Raster ras = rasterize(n, yaw, cell_);
    const double tol = 0.6;   // mm: a gap this small is a contact
    auto inside = [&](double px, double py) { return px * px + py * py <= R_ * R_; };
    // Keep the outline inside the wall (the gripper cannot push a nugget into it).
    double best_x = x, best_y = y;
    PlaceResult res;
    std::vector<double> cx, cy;
    double rest = 0;
    auto settle_at = [&](double px, double py, bool *fits) {
        const int c0 = int(std::lround((px + ras.x0 + half_) / cell_)), r0 = int(std::lround((py + ras.y0 + half_) / cell_));
        double top = -1e9;
        *fits = true;
        for (int j = 0; j < ras.rows; j++)
            for (int i = 0; i < ras.cols; i++) {
                const float lo = ras.lo[size_t(j) * ras.cols + i];
                if (std::isnan(lo)) continue;
                const int wc = c0 + i, wr = r0 + j;
                if (wc < 0 || wr < 0 || wc >= n_ || wr >= n_ || !inside(-half_ + wc * cell_, -half_ + wr * cell_)) {
                    *fits = false;
                    continue;
                }
                top = std::max(top, double(at(wc, wr)) - lo);
            }
        cx.clear();
        cy.clear();
        for (int j = 0; j < ras.rows; j++)
            for (int i = 0; i < ras.cols; i++) {
                const float lo = ras.lo[size_t(j) * ras.cols + i];
                if (std::isnan(lo)) continue;
                const int wc = c0 + i, wr = r0 + j;
                if (wc < 0 || wr < 0 || wc >= n_ || wr >= n_) continue;
                if (!inside(-half_ + wc * cell_, -half_ + wr * cell_)) {
                    cx.push_back(ras.x0 + i * cell_ - ras.com_x), cy.push_back(ras.y0 + j * cell_ - ras.com_y);   // wall
                    continue;
                }
                if (double(at(wc, wr)) - lo >= top - tol)
                    cx.push_back(ras.x0 + i * cell_ - ras.com_x), cy.push_back(ras.y0 + j * cell_ - ras.com_y);
            }
        return top;
    };
    double px = x, py = y;
    bool fits = true;
    for (int it = 0; it < 60; it++) {
        rest = settle_at(px, py, &fits);
        best_x = px, best_y = py;
        // Resting on 3 contacts around the centre of mass: no angular gap of half a turn or more.
        bool under = false;
        std::vector<double> ang;
        for (size_t k = 0; k < cx.size(); k++) {
            if (cx[k] * cx[k] + cy[k] * cy[k] < 2.25) under = true;
            ang.push_back(std::atan2(cy[k], cx[k]));
        }
        std::sort(ang.begin(), ang.end());
        double gap = 0, gap_mid = 0;
        for (size_t k = 0; k < ang.size(); k++) {
            const double a0 = ang[k], a1 = k + 1 < ang.size() ? ang[k + 1] : ang[0] + 2 * kPi;
            if (a1 - a0 > gap) gap = a1 - a0, gap_mid = (a0 + a1) / 2;
        }
        res.contacts = int(cx.size());
        if (under || (ang.size() >= 3 && gap < kPi)) { res.stable = true; break; }
        if (ang.empty()) break;
        // It tips towards the unsupported side: slide one cell that way and drop again.
        const double nx = px + cell_ * std::cos(gap_mid), ny = py + cell_ * std::sin(gap_mid);
        bool f2;
        const double r2 = settle_at(nx, ny, &f2);
        // It slides only downhill: where one cell further is no lower (a flat face
        // under it, or the wall), the real nugget tips onto 3 points in place,
        // which the height-field model keeps as the resting height found here.
        if ((!f2 && fits) || r2 >= rest - 0.05) { rest = settle_at(px, py, &fits); break; }
        px = nx, py = ny;
        res.slide_mm += cell_;
    }
    res.x = best_x, res.y = best_y, res.z = rest;
    res.fall_mm = z - rest;
    // Write the nugget into the world: its top into the height field, its volume into the slabs and the section.
    const int c0 = int(std::lround((best_x + ras.x0 + half_) / cell_)), r0 = int(std::lround((best_y + ras.y0 + half_) / cell_));
    const int mid_row = (n_ - 1) / 2;
    for (int j = 0; j < ras.rows; j++)
        for (int i = 0; i < ras.cols; i++) {
            const size_t k = size_t(j) * ras.cols + i;
            if (std::isnan(ras.lo[k])) continue;
            const int wc = c0 + i, wr = r0 + j;
            if (wc < 0 || wr < 0 || wc >= n_ || wr >= n_ || !inside(-half_ + wc * cell_, -half_ + wr * cell_)) continue;
            const double lo = rest + ras.lo[k], hi = rest + ras.hi[k];
            at(wc, wr) = std::max(at(wc, wr), float(hi));
            for (int s = std::max(0, int(lo / slab_)); s <= int(hi / slab_) && s < int(slabs_.size()); s++) {
                const double a = std::max(lo, s * slab_), b = std::min(hi, (s + 1) * slab_);
                if (b > a) slabs_[size_t(s)] += (b - a) * cell_ * cell_;
            }
            if (wr == mid_row)
                for (int zr = std::max(0, int(lo / 2)); zr <= int(hi / 2) && zr < zrows_; zr++) section_[size_t(zr) * n_ + wc] = 1;
        }
    vol_ += n.volume_mm3;
    mass_ += n.mass_g;
    count_++;
    return res;
}

double World::mean_level(double r_min, double r_max) const
{
    double s = 0;
    long k = 0;
    for (int r = 0; r < n_; r++)
        for (int c = 0; c < n_; c++) {
            const double x = -half_ + c * cell_, y = -half_ + r * cell_, rr = std::sqrt(x * x + y * y);
            if (rr < r_min || rr > r_max || rr > R_) continue;
            s += at(c, r), k++;
        }
    return k ? s / double(k) : 0;
}

int World::bulk_fill(Supply kind, double r_min, double r_max, double level, int max, uint64_t seed, uint64_t *next_id)
{
    Rng r(seed * 31 + *next_id);
    int dropped = 0;
    r_max = std::min(r_max, R_ - 8);
    while (dropped < max) {
        if (dropped % 20 == 0 && mean_level(r_min, r_max) >= level) break;
        const Nugget n = make_nugget(seed, (*next_id)++, kind);
        const double rr = std::sqrt(r.u(r_min * r_min, r_max * r_max)), th = r.u(0, 2 * kPi);
        pour(n, r.u(0, 2 * kPi), rr * std::cos(th), rr * std::sin(th), r_max);
        dropped++;
    }
    return dropped;
}

PlaceResult World::pour(const Nugget &n, double yaw, double x, double y, double r_max)
{
    // Poured nuggets roll down any slope steeper than the angle of repose (35 degrees):
    // move the drop point to the neighbour (12, 25 or 40 mm away) that lies most
    // below that slope, until none does; piles become cones, not towers.
    const double k_repose = 0.7;
    for (int it = 0; it < 60; it++) {
        const double h0 = height(x, y);
        double best = 0, bx = x, by = y;
        for (double d : {12.0, 25.0, 40.0})
            for (int k = 0; k < 8; k++) {
                const double nx = x + d * std::cos(k * kPi / 4), ny = y + d * std::sin(k * kPi / 4);
                if (nx * nx + ny * ny > r_max * r_max) continue;
                const double excess = h0 - height(nx, ny) - k_repose * d;
                if (excess > best) best = excess, bx = nx, by = ny;
            }
        if (best <= 0) break;
        x = bx, y = by;
    }
    return place(n, yaw, x, y, depth_ + 200);
}

std::vector<double> World::slab_density() const
{
    std::vector<double> d(slabs_.size());
    for (size_t i = 0; i < d.size(); i++) d[i] = slabs_[i] / (kPi * R_ * R_ * slab_);
    return d;
}

double World::density_pct() const
{
    const double lvl = mean_level(0, R_);
    return lvl > 0 ? 100 * vol_ / (kPi * R_ * R_ * lvl) : 0;
}

}  // namespace sim
}  // namespace racs
