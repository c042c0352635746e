#include "vte_planner.h"

#include "crucible_map.h"
#include "log.h"

#include <chrono>

#include <racs/pack.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace racs {

static std::string st(int rc) { return std::string(racs_strerror(rc)) + " (" + racs_status_name(rc) + ")"; }

VtePlanner::VtePlanner(const Config &c) : c_(c)
{
    const Grid m = crucible_map_empty(c);
    w_ = m.cols;
    h_ = m.rows;
    racs_pack_config pc = racs_pack_config_default();
    pc.width = w_;
    pc.height = h_;
    pc.cell_mm = c.sga_cell_mm;
    pc.item_max = int(std::ceil(160.0 / c.sga_cell_mm));   // larger than any packable nugget (76 mm)
    pc.cost = RACS_PACK_LOWEST;
    pc.dh_mm = c.pack_dh_mm;
    pc.yaw_steps = c.pack_yaw_steps;
    pc.tilt_max_deg = 0;
    pc.space = RACS_PACK_ANNULUS;
    pc.annulus_mm = c.pack_annulus_mm;
    // Container coordinates start at the edge of cell (0, 0); the crucible axis is the map's centre.
    pc.cyl_cx_mm = 0.5 * c.sga_cell_mm - m.x0_mm;
    pc.cyl_cy_mm = 0.5 * c.sga_cell_mm - m.y0_mm;
    pc.cyl_radius_mm = c.crucible_in * 25.4 / 2;
    pc.crown_rim_mm = c.crucible_depth_mm - c.rim_margin_mm;
    pc.crown_height_mm = 0;
    int rc = racs_pack_create(&pc, &pk_);
    if (rc < 0) throw std::runtime_error("VTE packer: " + st(rc));
}

VtePlanner::~VtePlanner() { racs_pack_destroy(pk_); }

void VtePlanner::set_container(const Grid &C)
{
    if (C.cols != w_ || C.rows != h_) throw std::runtime_error("crucible map does not match the packer's container");
    // Container: unseen cells and cells outside the crucible are wall.
    const double R = c_.crucible_in * 25.4 / 2;
    std::vector<float> heights(C.z.size());
    std::vector<uint8_t> mask(C.z.size());
    for (int r = 0; r < h_; r++)
        for (int col = 0; col < w_; col++) {
            const size_t i = size_t(r) * w_ + col;
            const double x = C.x_of(col), y = C.y_of(r);
            const bool in = x * x + y * y <= R * R && !std::isnan(C.z[i]);
            mask[i] = in;
            heights[i] = in ? C.z[i] : float(c_.crucible_depth_mm);
        }
    prepared_.clear();
    int rc = racs_pack_set_container(pk_, heights.data(), size_t(w_), mask.data(), size_t(w_));
    if (rc < 0) throw std::runtime_error("VTE container: " + st(rc));
    prepared_ = C.z;
}

void VtePlanner::prepare(const Grid &C) { set_container(C); }

Placement VtePlanner::plan(const Grid &C, const Grid &L)
{
    if (std::fabs(C.cell_mm - L.cell_mm) > 1e-9) throw std::runtime_error("crucible and nugget grids differ in resolution");
    auto now = [] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count(); };
    const double t0 = now();
    // The container is already this map when prepare() saw it (bitwise, NaN included).
    const bool same = prepared_.size() == C.z.size() &&
                      std::memcmp(prepared_.data(), C.z.data(), C.z.size() * sizeof(float)) == 0;
    if (!same) set_container(C);
    const double t1 = now();
    // Item: the seen lower half; the top assumed at the TCP (z = 0).
    std::vector<float> bottom(L.z.size()), top(L.z.size(), 0.f);
    std::vector<uint8_t> im(L.z.size());
    float bmin = 0;
    for (size_t i = 0; i < L.z.size(); i++) {
        im[i] = !std::isnan(L.z[i]);
        bottom[i] = im[i] ? std::min(L.z[i], 0.f) : 0.f;
        if (im[i]) bmin = std::min(bmin, bottom[i]);
    }
    racs_pack_result res;
    int rc = racs_pack_place(pk_, L.cols, L.rows, bottom.data(), top.data(), size_t(L.cols), im.data(), size_t(L.cols), &res);
    RLOG_DEBUG("vte: container %.2f ms (%s), search %.2f ms (%ld placements evaluated)", t1 - t0,
               same ? "prepared" : "set now", now() - t1, res.evaluations);
    Placement p;
    if (rc == RACS_ENOTFOUND) {
        p.rejected = true;
        switch (res.reason) {
        case RACS_PACK_REJECT_DH: p.reason = "dh"; p.bulk_fill = true; break;
        case RACS_PACK_REJECT_CROWN: p.reason = "full"; p.bulk_fill = false; break;
        case RACS_PACK_REJECT_WALL: p.reason = "wall"; p.bulk_fill = true; break;
        case RACS_PACK_REJECT_UNSTABLE: p.reason = "unstable"; p.bulk_fill = true; break;
        case RACS_PACK_REJECT_CRITERION: p.reason = "criterion"; p.bulk_fill = true; break;
        default: p.reason = "no_position"; p.bulk_fill = true; break;
        }
        return p;
    }
    if (rc < 0) throw std::runtime_error("VTE packer: " + st(rc));
    // The item frame's origin is the matrix centre; the TCP sits at -centre in it.
    const double cx = L.x0_mm + (0.5 * L.cols - 0.5) * L.cell_mm, cy = L.y0_mm + (0.5 * L.rows - 0.5) * L.cell_mm;
    const double yaw = res.yaw_deg * 3.14159265358979323846 / 180;
    const double ox = C.x0_mm - 0.5 * C.cell_mm + res.x_mm, oy = C.y0_mm - 0.5 * C.cell_mm + res.y_mm;
    p.x_mm = ox + std::cos(yaw) * -cx - std::sin(yaw) * -cy;
    p.y_mm = oy + std::sin(yaw) * -cx + std::cos(yaw) * -cy;
    // The TCP height from the item's lowest point: res.z_mm is the height of the
    // packer's rotation centre (the middle of the item's z range), not of the
    // item frame's origin as racs/pack.h says (half the nugget too low);
    // bottom_mm is unambiguous without tilt.
    p.z_mm = res.bottom_mm - bmin;
    p.rz_deg = res.yaw_deg;
    p.cost = res.cost;
    p.contacts = res.contacts;
    return p;
}

}  // namespace racs
