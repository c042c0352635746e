// rigid_world.h - the crucible and its charge as rigid bodies in Bullet
// (docs/demo.md, "The rigid-body world"): a static fused-silica crucible of
// the CZ shape (cylinder over a rounded bottom), each nugget a dynamic body
// with the convex hull of its mesh and the mass of its silicon. Placing a
// nugget lowers it along the commanded pose until it touches (the
// force-controlled descent), releases it and lets the engine settle it;
// pours drop nuggets from a low height over n x n overlapping regions.
// Fixed time step, fixed insertion order, one thread: the same seed gives
// the same charge.
#pragma once
#include "rigs/simulated/engine_params.h"
#include "rigs/simulated/nugget.h"

#include <algorithm>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace racs {
namespace sim {

// The crucible's inside: a CZ crucible's rounded bottom (a large floor radius
// blending into the wall through a corner radius), or a flat floor for tests
// that need a plane.
enum class Bottom { cz_rounded, flat };

class RigidWorld {
public:
    RigidWorld(double diameter_in, double depth_mm, double cell_mm, double crown_mm, Bottom bottom = Bottom::cz_rounded,
               const EngineParams &params = EngineParams());
    ~RigidWorld();
    RigidWorld(const RigidWorld &) = delete;
    RigidWorld &operator=(const RigidWorld &) = delete;
    // Lowers nugget n, rotated by yaw about its TCP, along the vertical through
    // the commanded TCP (x, y, z) until the contact force passes the threshold
    // (wherever that is: above or below z), releases it and settles the world.
    PlaceResult place(const Nugget &n, double yaw_rad, double x, double y, double z);
    // The two halves of place(), for a robot that goes on while the nugget
    // settles: release() lowers and lets go (the returned result has only
    // contact_z), settle_released() settles the world and measures the rest.
    // Between them the world must not be touched; release() after release()
    // settles the first one itself.
    PlaceResult release(const Nugget &n, double yaw_rad, double x, double y, double z);
    PlaceResult settle_released();
    bool releasing() const { return released_.pending; }
    // Bulk fill (§5.1): the disc r_min <= r <= r_max in n x n partially
    // overlapping square regions, each filled in turn with nuggets of `kind`
    // dropped from drop_height_mm() above the surface, until the mean level
    // there reaches `level_mm` or `max` nuggets were dropped. Returns how many.
    // live_mm > 0: each batch lands on the bodies under its own region whose
    // top lies within live_mm of the top surface, which it can move (the top
    // layer compacts under the impacts); 0: on the charge made static (only
    // the batch moves); < 0: as EngineParams::pour_on_static says.
    // The bodies are tagged `origin` (BodyState).
    int bulk_fill(Supply kind, double r_min, double r_max, double level_mm, int max, uint64_t seed, uint64_t *next_id,
                  double live_mm = -1, Origin origin = Origin::pour);
    // The shape bulk_fill draws its nuggets as (dented unless set); whoever
    // draws the placed nuggets (the sim port's GRASP) draws them the same way.
    void set_nugget_shape(NuggetShape s) { shape_ = s; }
    NuggetShape nugget_shape() const { return shape_; }
    // Pours one nugget at (x, y) from the drop height (a discarded nugget, tagged so).
    PlaceResult pour(const Nugget &n, double yaw_rad, double x, double y, double r_max);
    // Shakes the charge (horizontal sinusoidal motion of the crucible at
    // `accel_g` peak for `seconds`, then settle): the densest random packing
    // this population reaches in this engine.
    void shake(double accel_g, double seconds);
    // Raises the surface inside the wall to z(x, y) where that is higher (a
    // solid seen by the cameras, not a body: tests of the scanners at any
    // height without pouring a whole charge).
    template <class F> void raise_surface(F z)
    {
        for (int r = 0; r < n_; r++)
            for (int c = 0; c < n_; c++) {
                const double x = -half_ + c * cell_, y = -half_ + r * cell_;
                if (x * x + y * y > R_ * R_) continue;
                float &b = base_[size_t(r) * n_ + c], &g = ground_[size_t(r) * n_ + c];
                if (float(z(x, y)) > b) base_id_[size_t(r) * n_ + c] = -1;
                b = std::max(b, float(z(x, y)));
                g = std::max(g, float(z(x, y)));
            }
        raised_ = true;
        refresh_field();
    }
    double mean_level(double r_min, double r_max) const;
    // The first surface of a body, the crucible or the cell floor on the
    // segment from -> to (mm), as the engine holds it (each nugget its hull
    // grown by the margin, clipped by its face planes; the bodies whose boxes
    // the segment crosses come from the broadphase; a start inside a hull is
    // a hit at 0; bodies retired deep under the charge are not in it, nor are surfaces
    // raised by raise_surface): false if the segment meets none. *frac: where
    // along the segment (0 .. 1), *normal: the outward unit normal there.
    bool ray_hit(const Vec3 &from, const Vec3 &to, double *frac, Vec3 *normal) const;
    // The same against one body alone (cheap: no broadphase), and the body
    // whose top is the top surface at (x, y) (-1: the crucible, or outside).
    bool ray_hit_body(int body, const Vec3 &from, const Vec3 &to, double *frac, Vec3 *normal) const;
    int top_body(double x, double y) const;
    // Whether raise_surface put solids into the field that the engine does not have.
    bool has_raised_surface() const { return raised_; }
    double height(double x, double y) const;          // bilinear over the bodies' top surface, walls outside R
    double floor_z(double r) const;                   // the crucible's inside bottom at radius r
    double top_inside() const { return top_; }        // highest point of the charge inside the wall
    double radius() const { return R_; }
    double depth() const { return depth_; }
    double cell() const { return cell_; }
    int cols() const { return n_; }
    double x0() const { return -half_; }
    const std::vector<float> &field() const { return h_; }
    double nugget_volume() const { return vol_; }     // every body's, the spilled ones too
    double nugget_mass() const { return mass_; }
    int nuggets() const { return count_; }
    // density per 10 mm slab: nugget volume in the slab / crucible volume of the slab
    std::vector<double> slab_density() const;
    double slab_mm() const { return slab_; }
    // side section through y = 0: section()[z * cols() + x] = 1 where nugget material is (2 mm rows)
    const std::vector<uint8_t> &section() const;
    int section_rows() const { return zrows_; }
    // silicon inside the crucible up to the mean surface level / the crucible's volume to that level
    double density_pct() const;
    double crucible_volume_to(double level_mm) const;
    // Crucible protection over the whole run so far, and the stickers now:
    // bodies inside the crucible with >= 50 mm² of hull faces on the
    // wall. Spilled bodies came to rest outside the wall's inside (over the
    // lip, on the cell floor): not part of the charge, not stickers.
    Protection protection_max() const { return prot_max_; }
    Protection last_fill_protection() const { return prot_fill_; }
    int stickers() const;
    int spilled() const;
    struct BodyState {
        uint64_t id;
        Origin origin;
        double x, y, z;            // centre of mass (mm)
        double volume_mm3;
        double wall_face_mm2;      // hull faces lying on the wall's inside, below the rim
        bool sticker, spilled;
    };
    std::vector<BodyState> body_states() const;
    // The engine's work so far: simulated seconds, settles, and settles that
    // reached their time limit with something still moving.
    double simulated_s() const { return sim_s_; }
    int settles() const { return settles_; }
    int settle_timeouts() const { return timeouts_; }
    static double drop_height_mm() { return 30; }
    static std::string engine();                      // "Bullet 3.24"

private:
    struct Engine;
    double drop_z(const Nugget &n, double yaw, double x, double y) const;
    void freeze(size_t body);
    void thaw(size_t body);
    BodyState state_of(size_t body) const;
    void add_cell_floor();
    bool buried(size_t body, double depth_mm) const;
    void set_live_window(double x0, double y0, double x1, double y1, double margin_mm, double depth_mm);
    void rebuild_base(double x0, double y0, double x1, double y1);
    void retire_buried();
    void update_parking();
    void freeze_resting();
    void refresh_field();
    // Raises a field (the top surface, or the crucible's) to a posed body's top inside the wall.
    // ids[cell] becomes id where the body raises the cell.
    void raise_to_top(const std::vector<Vec3> &wv, const std::vector<int> &tri, std::vector<float> *field,
                      std::vector<int32_t> *ids, int32_t id) const;
    // watch_from: the first body whose rest ends the settle (0: every live body).
    double settle(Protection *p, int *steps, size_t watch_from = 0);
    double R_, depth_, cell_, half_, slab_;
    Bottom bottom_;
    NuggetShape shape_ = NuggetShape::dented;
    int n_, zrows_;
    std::vector<float> ground_, base_, h_;            // crucible (+ raised solids); + frozen bodies; top of everything
    std::vector<int32_t> base_id_, h_id_;             // the body whose top is base_ / h_ there (-1: the crucible)
    mutable std::vector<uint8_t> section_;
    double vol_ = 0, mass_ = 0;
    int count_ = 0;
    float top_ = 0;
    double sim_s_ = 0;
    int settles_ = 0, timeouts_ = 0;
    bool last_asleep_ = false;                        // the last settle ended with everything at rest
    bool raised_ = false;                             // raise_surface was called
    // figures of the field cached until it next changes (refresh_field)
    struct LevelCache {
        uint64_t version = 0;
        double r_min = 0, r_max = 0, level = 0;
    };
    uint64_t field_version_ = 1;
    mutable std::array<LevelCache, 4> level_cache_{};
    mutable size_t level_cache_next_ = 0;
    mutable uint64_t density_version_ = 0;
    mutable double density_cache_ = 0;
    double density_now() const;
    bool have_window_ = false;                        // the live window of the next settle (mm), for parking
    double window_[4] = {0, 0, 0, 0};
    Protection prot_max_, prot_fill_;
    struct Released {                                 // the nugget release() let go of, until it has settled
        bool pending = false;
        double x = 0, y = 0, z = 0;                   // the commanded TCP
        Vec3 com{0, 0, 0};                            // its centre of mass from the TCP
        PlaceResult res;                              // contact_z so far
    } released_;
    std::unique_ptr<Engine> e_;
};

}  // namespace sim
}  // namespace racs
