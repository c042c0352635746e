#!/usr/bin/env python3
"""The robot controller of the simulated cell (docs/demo.md).

It starts racs-simcell (racsd's cell on the rendered virtual rig, the firmware
under simavr), then charges the crucible by the procedure of thesis §1.2,
talking to racsd over TCP with the §5.1 handshake (NGA, SGA, PACK, PLACE,
BULK_DONE; docs/robot-protocol.md) exactly as a robot program would, and to
its own arm (the virtual robot: GRASP, PUT, DISCARD, BULK) on the sim port:

  1. a bed layer of small nuggets in bulk;
  2. alternating rings of wall nuggets, placed one by one where the packer
     says, and a bulk centre fill up to the ring's level, until the charge is
     10 cm below the rim;
  3. the crown, larger nuggets placed one by one;
  a rejection sends the nugget to the bulk centre with a bulk fill (§5.1).

At the end it writes the report (summary.json, report.md, PNG figures) into
--out, also when the run stops on an error or a signal: then summary.json says
`completed: false` with the error, and the report shows what was charged so
far. Exit status 0 when the charge finished and every planned placement was
executed.
"""
import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bindings", "python"))
from racs.robot import Client, SimArm, fields  # noqa: E402  (the shared robot-side client)


class Cell:
    """racsd's robot port (self.r) and the virtual robot's sim port (self.sim)."""

    def __init__(self, port, sim_port):
        # racsd answers every request; on a starved machine (load 25 seen) a scan
        # can take over a minute of wall time, so the wait is long (a hang still
        # ends there, or at the test's timeout)
        self.r = Client(port, timeout=300)
        # a bulk fill or the shake is a rigid-body simulation of hundreds of
        # bodies: minutes on a loaded machine
        self.sim = SimArm(sim_port, timeout=900)
        self.notices = self.r.notices
        self.spent = {}   # wall seconds per request verb since the last take_spent()

    def _timed(self, line, f):
        t = time.time()
        try:
            return f(line)
        finally:
            v = line.split(" ", 1)[0].lower()
            self.spent[v] = self.spent.get(v, 0.0) + time.time() - t

    def take_spent(self):
        """The wall time each verb took since the last call, in s (a cycle's breakdown)."""
        s, self.spent = self.spent, {}
        return {k: round(v, 4) for k, v in s.items()}

    def job(self, line):
        """Sends a §5.1 request and waits for its final answer (DONE/FAIL/ERR/PLACEMENT)."""
        return self._timed(line, self.r.job)

    def arm(self, line):
        return self._timed(line, self.sim.ask)

    def drain_notice(self):
        # A NOTICE BULKFILL follows its DONE PACK; read it before the next request.
        self.r.settimeout(60)   # it follows at once; a starved machine delays it
        try:
            self.notices.append(self.r.line())
        finally:
            self.r.settimeout(300)


CROWN_FULL_STREAK = 5   # "full" rejections in a row that end the crown
RING_FILL_RIM_CLEAR_MM = 20   # annulus fills stop this far below the rim


class Progress:
    def __init__(self, total, quiet):
        self.total, self.quiet, self.t0 = total, quiet, time.time()

    def show(self, placed, rejected, phase, level, rim):
        if self.quiet:
            return
        n = 30
        # the budget of placed nuggets or the fill level, whichever is further along
        k = min(n, int(n * max(placed / max(1, self.total), level / max(1.0, rim))))
        sys.stderr.write("\r[%s%s] %d/%d placed, %d rejected | %-8s level %5.1f / rim %5.1f mm | %5.0f s " % (
            "#" * k, "." * (n - k), placed, self.total, rejected, phase, level, rim, time.time() - self.t0))
        sys.stderr.flush()

    def done(self):
        if not self.quiet:
            sys.stderr.write("\n")


def charge(cell, a, log, acc):
    """Charges by §1.2. acc receives the run's state, cycles, placements and
    PUTs as they grow, so a run stopped by an error can still be reported."""
    R = a.crucible * 25.4 / 2
    lv = cell.arm("LEVEL")
    rim = float(lv["rim"])
    ring_n = a.ring or max(6, round(2 * math.pi * (R - 30) / 45))
    bed_mm = a.bed_mm or (40 if a.crucible < 30 else 60)
    crown_start = rim - 100                      # §1.2: rings up to 10 cm below the rim
    cycles, placements, puts = [], [], []
    st = {"placed": 0, "rejected": 0, "bulk_fills": 0, "rings": 0, "crown": 0, "streak": 0, "phase_reached": "bed"}
    acc.update(st=st, cycles=cycles, placements=placements, puts=puts)
    prog = Progress(a.nuggets, a.quiet)

    def bulk_center(level):
        r = cell.arm("BULK region=center level=%.1f%s" % (level, live))
        st["bulk_fills"] += 1
        log.append({"event": "bulk_center", "level": level, "dropped": int(r["dropped"])})

    # the pours' live top layer (--live-mm; the sim port's default otherwise)
    live = " live=%g" % a.live_mm if a.live_mm >= 0 else ""
    r = cell.arm("BULK region=bed level=%.1f%s" % (bed_mm, live))
    log.append({"event": "bed", "level": bed_mm, "dropped": int(r["dropped"])})
    if a.prefill_mm > 0:
        # Not the §1.2 procedure: the rings below prefill_mm are poured in bulk
        # (to reach the crown phase in minutes; the report says so).
        # in 25 mm lifts: one BULK request of ~20 000 nuggets outlasts the sim
        # port's 60 s reply timeout on a loaded machine
        for _ in range(400):
            now = float(cell.arm("LEVEL density=0")["all"])
            if now >= a.prefill_mm:
                break
            lift = min(a.prefill_mm, now + 25)
            r = cell.arm("BULK region=center level=%.1f" % lift)
            r2 = cell.arm("BULK region=ring level=%.1f" % lift)
            log.append({"event": "prefill", "level": lift, "dropped": int(r["dropped"]) + int(r2["dropped"])})
            prog.show(0, 0, "prefill", now, rim)
        st["prefill_mm"] = a.prefill_mm
    st["bed_density_pct"] = float(cell.arm("LEVEL")["density_pct"])   # the bulk-poured bed alone
    phase = "ring"
    sga_mode = "global"
    in_ring = 0
    full_streak = 0

    held = None   # (GRASP reply, NGA reply) of the nugget fetched while the last one settled

    def fetch(kind):
        """Grasps the next nugget of a supply class and carries it across the NGA's line."""
        g = cell.arm("GRASP kind=%s" % kind)
        d = cell.job("NGA speed=%g" % a.speed)
        if d.startswith("FAIL NGA"):             # scanned nothing usable: scan it once more
            d = cell.job("NGA speed=%g" % a.speed)
        return g, d

    def one(kind):
        """One nugget cycle. Returns 'placed', 'rejected' or 'full'."""
        nonlocal sga_mode, held
        t0 = time.time()
        # A nugget fetched during the last settle is of the phase it was fetched
        # in: at the switch from the rings to the crown the first crown nugget
        # is the wall-class one the robot already holds.
        g, d = held if held else fetch(kind)
        held = None
        if d.startswith("FAIL NGA"):             # still nothing: set it aside into the bulk
            cell.arm("DISCARD")
            st["rejected"] += 1
            cycles.append({"nugget": int(g["id"]), "mass_g": float(g["mass_g"]), "kind": kind, "phase": phase,
                           "result": "reject:nga", "scan_s": 0, "extraction_s": 0, "planning_s": 0,
                           "cycle_s": time.time() - t0, "spent_s": cell.take_spent()})
            return "rejected"
        if not d.startswith("DONE NGA"):
            raise RuntimeError(d)
        if a.fail_camera_after >= 0 and st["placed"] >= a.fail_camera_after:
            cell.arm("CAMERA state=stop")        # fault injection (the report of a failed run is tested)
        t_sga = time.time()
        d = cell.job("SGA mode=%s" % sga_mode)
        # e.g. a map with nothing seen, or a scan refused for lost FRAME records or
        # an unanswered controller command on a starved machine: scan the whole
        # crucible again, up to 3 times (a stopped camera fails every time)
        for _ in range(3):
            if not d.startswith("FAIL SGA"):
                break
            st["sga_retries"] = st.get("sga_retries", 0) + 1
            log.append({"event": "sga_retry", "reply": d})
            d = cell.job("SGA mode=global")
        if not d.startswith("DONE SGA"):
            raise RuntimeError(d)
        sga_mode = "auto"
        times = cell.arm("TIMES")
        t_pack = time.time()
        # §1.2: the rings' wall nuggets go into the outer annulus; the crown's
        # anywhere in the crucible (racsd searches the whole map then)
        d = cell.job("PACK space=whole" if kind == "crown" else "PACK")
        t_plan = time.time() - t_pack
        if not d.startswith("DONE PACK"):
            raise RuntimeError(d)
        f = fields(d)
        rec = {"nugget": int(g["id"]), "mass_g": float(g["mass_g"]), "kind": kind, "phase": phase,
               "scan_s": float(times["nga_scan"]) + float(times["sga_scan"]),
               "extraction_s": float(times["nga_extract"]) + float(times["sga_extract"]),
               "planning_s": t_plan, "sga_frames": int(times["sga_frames"]), "nga_frames": int(times["nga_frames"])}
        if f.get("result") == "reject":
            rec["result"] = "reject:" + f.get("reason", "")
            sec = cell.arm("SECTOR")             # where the lowest sector lay (dh is measured from it)
            lv = cell.arm("LEVEL density=0")
            rec.update(sector_r=float(sec["r"]), sector_z=float(sec["z"]), sector_true_z=float(sec.get("true_z", "nan")), ring_level=float(lv["ring"]),
                       center_level=float(lv["center"]))
            cell.arm("DISCARD")                  # the nugget is poured into the bulk centre
            st["rejected"] += 1
            if f.get("bulk_fill") == "1":
                # §5.1: nothing fits within dh of the lowest sector: the rejection
                # starts a bulk fill, then BULK_DONE. Where the centre lies below
                # the ring, a centre fill of all sizes up to just above the ring
                # (a fill only up to the ring's mean leaves the centre's lowest
                # 19 mm hole where it was, and the next wall nugget is rejected
                # again); where the centre is already the higher, the annulus is
                # the low part (often a trench the SGA cannot see into, which the
                # packer treats as wall): small nuggets into its gaps. Repeated
                # rejections fill a little further, never more than 30 mm above
                # the ring (no centre pile running away from the rings).
                # No annulus fill reaches higher than RING_FILL_RIM_CLEAR_MM below
                # the rim: poured at the lip, small nuggets roll over it (spills).
                cell.drain_notice()
                st["streak"] += 1
                lift = min(30.0, 10.0 * st["streak"])
                ring, center = rec["ring_level"], rec["center_level"]
                ring_to = min(center, ring + lift, rim - RING_FILL_RIM_CLEAR_MM)
                if center < ring + lift:
                    bulk_center(ring + lift)
                    rec["bulk"] = "center"
                elif ring_to > ring:
                    r = cell.arm("BULK region=ring level=%.1f max=80%s" % (ring_to, live))
                    st["bulk_fills"] += 1
                    rec["bulk"] = "ring"
                    log.append({"event": "bulk_ring", "dropped": int(r["dropped"])})
                else:
                    # The annulus is at the lip: nothing is poured. In the crown
                    # the packer still finds nothing within dh of its lowest
                    # sector (the annulus by the wall), so such a rejection ends
                    # the crown as "full" does.
                    rec["bulk"] = "none:rim"
                ok = cell.r.cmd("BULK_DONE")
                if not ok.startswith("OK BULK_DONE"):
                    raise RuntimeError(ok)
                # A bulk fill changes the surface all over its region, not in
                # the last placement's band: the next scan is global (racsd's
                # auto mode forces that after BULK_DONE too; said here).
                sga_mode = "global"
            rec["cycle_s"] = time.time() - t0
            rec["spent_s"] = cell.take_spent()
            cycles.append(rec)
            at_lip = phase == "crown" and rec.get("bulk") == "none:rim"
            return "full" if f.get("reason") == "full" or at_lip else "rejected"
        p = cell.job("PLACE")
        if not p.startswith("PLACEMENT"):
            raise RuntimeError(p)
        pf = fields(p)
        placements.append(pf)
        # PLACEMENT: x, y, z and the tool's turn R = Rz(rz) Ry(ry) Rx(rx) (docs/robot-protocol.md);
        # the virtual arm is 4-axis: it cannot follow a wrist tilt (pack_tilt_max_deg > 0).
        if abs(float(pf.get("rx_deg", 0))) > 1e-3 or abs(float(pf.get("ry_deg", 0))) > 1e-3:
            raise RuntimeError("the simulated arm places with 4 axes; this placement tilts the wrist: " + p)
        put = cell.arm("PUT x=%s y=%s z=%s rz=%s%s" % (pf["x_mm"], pf["y_mm"], pf["z_mm"], pf["rz_deg"],
                                                        "" if a.sync_put else " wait=0"))
        puts.append(put)
        # protocol 2: tell racsd where the nugget touched down (the PUT's force-limited
        # lowering measured it; robot frame), so it can check its map there
        if cell.r.protocol >= 2:
            rec["map_check"] = cell.r.placed(int(pf["cycle"]), "ok", float(put["contact_z"]))["map"]
        if not a.sync_put:
            # As a real robot does: while the released nugget settles, fetch the
            # next one and carry it across the NGA's line (the scan of the
            # crucible waits for the settle), then learn where this one rests.
            if st["placed"] + 1 < a.nuggets:
                held = fetch(kind)
            put.update(cell.arm("REST"))
        st["placed_volume_mm3"] = st.get("placed_volume_mm3", 0.0) + float(put["volume_mm3"])
        rec.update(result="placed", cycle=int(pf["cycle"]), plan_z=float(pf["z_mm"]), fall_mm=float(put["fall_mm"]),
                   contact_z=float(put["contact_z"]), rest_z=float(put["z"]), tilt_deg=float(put["tilt_deg"]),
                   slide_mm=float(put["slide_mm"]), contacts=int(put["contacts"]), supports=int(put["supports"]),
                   steps=int(put["steps"]), stable=int(put["stable"]), wall=int(put["wall"]), sticker=int(put["sticker"]),
                   map_z=float(put["map_z"]), scan_z=float(put["scan_z"]),
                   cycle_s=time.time() - t0, spent_s=cell.take_spent())
        if "pred_tilt_deg" in pf:   # racsd's physical trial (pack_trials > 0): its predicted rest
            rec.update(pred_tilt_deg=float(pf["pred_tilt_deg"]), pred_dz_mm=float(pf["pred_dz_mm"]),
                       pred_shift_mm=float(pf["pred_shift_mm"]))
        cycles.append(rec)
        st["placed"] += 1
        st["streak"] = 0
        return "placed"

    while st["placed"] < a.nuggets and st["rejected"] < a.max_rejects:
        if len(cycles) % 20 == 19:               # a long run can be followed (and judged if stopped)
            json.dump({"state": st, "cycles": cycles, "events": log}, open(os.path.join(a.out, "partial.json"), "w"))
        lv = cell.arm("LEVEL density=0")
        prog.show(st["placed"], st["rejected"], phase, float(lv["all"]), rim)
        st["phase_reached"] = phase
        if phase == "ring":
            if float(lv["ring"]) >= crown_start:
                if in_ring:
                    bulk_center(float(lv["ring"]))
                phase, sga_mode = "crown", "global"
                continue
            res = one("wall")
            if res == "full":
                phase, sga_mode = "crown", "global"
                continue
            in_ring += res == "placed"
            if in_ring >= ring_n:                # the ring is closed: bulk centre fill to its level
                bulk_center(float(cell.arm("LEVEL density=0")["ring"]))
                st["rings"] += 1
                in_ring, sga_mode = 0, "global"
        else:
            res = one("crown")
            st["crown"] += res == "placed"
            # reason=full rejects one nugget whose top would rise through the
            # virtual crown: a smaller one may still fit. The crown is done
            # after CROWN_FULL_STREAK such rejections in a row.
            full_streak = full_streak + 1 if res == "full" else 0
            if full_streak >= CROWN_FULL_STREAK or (a.crown and st["crown"] >= a.crown):
                break
    if phase == "ring" and in_ring:
        bulk_center(float(cell.arm("LEVEL density=0")["ring"]))   # the last, partial ring gets its centre fill too
    if a.pebbles_mm > 0:
        # small nuggets poured over the whole charge into the gaps the placed
        # ones and the centre fill left at the top (docs/demo.md, "Density")
        top = float(cell.arm("LEVEL density=0")["all"])
        plive = " live=%g" % a.pebbles_live_mm if a.pebbles_live_mm >= 0 else live
        r = cell.arm("BULK region=bed level=%.1f%s" % (top + a.pebbles_mm, plive))
        log.append({"event": "pebbles", "level": top + a.pebbles_mm, "dropped": int(r["dropped"])})
    lv = cell.arm("LEVEL density=0")
    prog.show(st["placed"], st["rejected"], phase, float(lv["all"]), rim)
    prog.done()
    st["phase_reached"] = phase
    return st, cycles, placements, puts


def pct(xs, f):
    """median, 10th and 90th percentile of f over xs (None when empty)."""
    v = sorted(f(x) for x in xs)
    if not v:
        return None
    q = lambda p: round(v[int(p * (len(v) - 1))], 2)
    return {"median": round(statistics.median(v), 2), "p10": q(0.1), "p90": q(0.9)}


def report(a, out, st, cycles, placements, puts, status_line, world_dir, run_dir, wall_s, error=None, pairing=None,
           shaken=None, shaken_ref=None):
    import numpy as np
    W = json.load(open(os.path.join(world_dir, "world.json")))
    n = W["n"]
    top = np.fromfile(os.path.join(world_dir, "top.f32"), np.float32).reshape(n, n)
    sec = np.fromfile(os.path.join(world_dir, "section.u8"), np.uint8).reshape(W["section_rows"], n)
    slabs = np.array(W["slab_density"])
    placed = [c for c in cycles if c["result"] == "placed"]
    executed = len(puts)
    recorded = sorted(d for d in os.listdir(os.path.join(run_dir, "cycles"))
                      if os.path.exists(os.path.join(run_dir, "cycles", d, "placement.yml")))
    baseline = 49.8 if a.crucible < 30 else 59.7
    predicted = [c for c in placed if "pred_tilt_deg" in c]
    trial_other = 0
    for d in recorded:
        m = re.search(r"^trial_rank: (\d+)", open(os.path.join(run_dir, "cycles", d, "placement.yml")).read(), re.M)
        trial_other += bool(m and int(m.group(1)) > 0)
    med = lambda k, xs: statistics.median([c[k] for c in xs]) if xs else 0.0
    summary = {
        "completed": error is None,
        "error": error,
        "crucible_in": a.crucible,
        "depth_mm": W["depth_mm"],
        "density_pct": round(W["density_pct"], 2),
        "human_baseline_pct": baseline,
        # the same bodies shaken in the same engine at the end (SHAKE), or the
        # same population poured into a crucible of its own and shaken beside
        # the charge (REFERENCE, --reference-level-mm): the densest random
        # packing of this charge's population; shaken_reference says which
        "shaken_density_pct": shaken,
        "shaken_reference": shaken_ref,
        "density_over_shaken": round(W["density_pct"] / shaken, 3) if shaken else None,
        "physics_engine": W["physics_engine"],
        "nugget_shape": W.get("nugget_shape", "dented"),   # racs-simcell --nugget-shape
        "sga_rays": W.get("sga_rays"),                      # racs-simcell --sga-rays
        # crucible protection (§1.1): nuggets resting with a face on the wall,
        # the largest contact impulse on the wall and on the bottom (N s)
        "stickers": W["stickers"],
        # which placements or pours left them (world/bodies.csv has every body)
        "stickers_by_origin": W.get("stickers_by_origin"),
        "stickers_placed_at_put": sum(c.get("sticker", 0) for c in placed),
        # nuggets that came to rest outside the crucible (over the lip)
        "spilled": W.get("spilled", 0),
        "spilled_by_origin": W.get("spilled_by_origin"),
        "wall_impulse_max_ns": round(W["wall_impulse_max_ns"], 5),
        "bottom_impulse_max_ns": round(W["bottom_impulse_max_ns"], 5),
        "settle_timeouts": W["settle_timeouts"],
        "nuggets_placed": st["placed"],
        "nuggets_rejected": st["rejected"],
        "bulk_fills": st["bulk_fills"],
        "sga_retries": st.get("sga_retries", 0),
        "rings_closed": st["rings"],
        "crown_nuggets": st["crown"],
        "phase_reached": st["phase_reached"],
        "nuggets_in_crucible": W.get("nuggets_in_crucible", W["nuggets"]),
        "bed_density_pct": round(st.get("bed_density_pct", 0.0), 2),
        "prefilled_in_bulk_to_mm": st.get("prefill_mm", 0),
        "placed_volume_fraction": round(st.get("placed_volume_mm3", 0.0) / max(1.0, W["volume_mm3"]), 4),
        "charge_kg": round(W.get("mass_in_crucible_g", W["mass_g"]) / 1000, 2),
        "mean_level_mm": round(W["mean_level_mm"], 1),
        "planned_placements": len(placements),
        "executed_placements": executed,
        "racsd_placement_files": len(recorded),
        "racsd_status": status_line,
        "cycle_s_median": round(med("cycle_s", cycles), 3),
        "scan_s_median": round(med("scan_s", cycles), 3),
        "extraction_s_median": round(med("extraction_s", cycles), 3),
        "planning_s_median": round(med("planning_s", cycles), 4),
        "fall_mm_median": round(med("fall_mm", placed), 2),
        "settled_stable_pct": round(100 * sum(c["stable"] for c in placed) / max(1, len(placed)), 1),
        "settled_3contacts_pct": round(100 * sum(c["stable"] and c["contacts"] >= 3 for c in placed) / max(1, len(placed)), 1),
        "settled_on_wall": sum(c["wall"] for c in placed),
        # where the TCP rested against the plan, and why: first contact of the
        # vertical drop minus plan = NGA share (true nugget vs scanned bottom on
        # racsd's map) + map share (true surface vs racsd's map); rest minus
        # first contact = the settle (tipping onto 3 contacts)
        "rest_minus_plan_abs_mm": pct(placed, lambda c: abs(c["rest_z"] - c["plan_z"])),
        "contact_minus_plan_mm": pct(placed, lambda c: c["contact_z"] - c["plan_z"]),
        "nga_share_mm": pct(placed, lambda c: c["map_z"] - c["plan_z"]),
        "map_share_mm": pct(placed, lambda c: c["contact_z"] - c["map_z"]),
        "settle_dz_mm": pct(placed, lambda c: c["rest_z"] - c["contact_z"]),
        "settle_tilt_deg": pct(placed, lambda c: c["tilt_deg"]),
        "settle_shift_mm": pct(placed, lambda c: c["slide_mm"]),
        # racsd's physical trial (pack_trials > 0), where the PLACEMENT carried
        # a prediction: actual minus predicted rest tilt and rest TCP height
        # (both against the plan), and how often the trial placed another
        # candidate than the packer's best (racsd's placement.yml: trial_rank)
        "pack_trials": a.pack_trials,
        "predicted_placements": len(predicted),
        "pred_tilt_deg": pct(predicted, lambda c: c["pred_tilt_deg"]),
        "pred_tilt_error_deg": pct(predicted, lambda c: c["tilt_deg"] - c["pred_tilt_deg"]),
        "pred_tilt_abs_error_deg": pct(predicted, lambda c: abs(c["tilt_deg"] - c["pred_tilt_deg"])),
        "pred_rest_z_error_mm": pct(predicted, lambda c: (c["rest_z"] - c["plan_z"]) - c["pred_dz_mm"]),
        "pred_rest_z_abs_error_mm": pct(predicted, lambda c: abs((c["rest_z"] - c["plan_z"]) - c["pred_dz_mm"])),
        "trial_chose_other": trial_other,
        "wall_s": round(wall_s, 1),
        "seed": a.seed,
        # racsd's frame pairing (the production pairer, hw_rig.h PairingStats) and serial link
        "pairing": pairing or {},
    }
    json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=1)
    json.dump(cycles, open(os.path.join(out, "cycles.json"), "w"), indent=0)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    R, x0, cell = W["radius_mm"], W["x0_mm"], W["cell_mm"]
    ext = [x0, x0 + (n - 1) * cell, x0, x0 + (n - 1) * cell]
    yy, xx = np.mgrid[0:n, 0:n]
    inside = (x0 + xx * cell) ** 2 + (x0 + yy * cell) ** 2 <= R * R
    figs = {}
    fig, ax = plt.subplots(figsize=(5, 4.3))
    im = ax.imshow(np.where(inside, top, np.nan), origin="lower", extent=ext, cmap="viridis")
    ax.set_title('%g" crucible, top view: %.1f %% dense' % (a.crucible, W["density_pct"]))
    ax.set_xlabel("x (mm)"); ax.set_ylabel("y (mm)")
    fig.colorbar(im, ax=ax, label="height (mm)")
    fig.tight_layout(); figs["top"] = os.path.join(out, "top_view.png"); fig.savefig(figs["top"], dpi=80); plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.imshow(sec, origin="lower", extent=[ext[0], ext[1], 0, W["section_rows"] * 2], cmap="Greys", aspect="auto")
    ax.axhline(W["depth_mm"], color="r", lw=1, label="rim")
    ax.axvline(-R, color="k", lw=1); ax.axvline(R, color="k", lw=1)
    ax.set_title("side section through y = 0 (black: silicon)")
    ax.set_xlabel("x (mm)"); ax.set_ylabel("z (mm)"); ax.legend(loc="upper right")
    fig.tight_layout(); figs["section"] = os.path.join(out, "side_section.png"); fig.savefig(figs["section"], dpi=80); plt.close(fig)

    fig, ax = plt.subplots(figsize=(4.5, 3.6))
    z = (np.arange(len(slabs)) + 0.5) * W["slab_mm"]
    keep = z <= W["mean_level_mm"] + 60
    ax.plot(100 * slabs[keep], z[keep], "-o", ms=2, label="simulated charge")
    ax.axvline(baseline, color="r", ls="--", label="human %.1f %%" % baseline)
    ax.axhline(W["mean_level_mm"], color="g", ls=":", label="mean level")
    ax.set_xlabel("density in the 10 mm slab (%)"); ax.set_ylabel("height (mm)"); ax.legend(fontsize=7)
    fig.tight_layout(); figs["density"] = os.path.join(out, "density_vs_height.png"); fig.savefig(figs["density"], dpi=80); plt.close(fig)

    if a.figure:                                 # the README's figure: the three side by side
        imgs = [plt.imread(figs[k]) for k in ("top", "section", "density")]
        h = max(i.shape[0] for i in imgs)
        pad = lambda i: np.pad(i, ((0, h - i.shape[0]), (0, 0), (0, 0)), constant_values=1.0)
        plt.imsave(a.figure, np.concatenate([pad(i) for i in imgs], axis=1))
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write('# Simulated charge, %g" crucible\n\n' % a.crucible)
        if error is not None:
            f.write("**The run stopped on an error** (phase %s, %d placed): `%s`. The figures show the charge so far.\n\n"
                    % (st.get("phase_reached"), st["placed"], error))
        f.write("| quantity | value |\n|---|---|\n")
        for k, v in summary.items():
            f.write("| %s | %s |\n" % (k, v))
        f.write("\n![top view](top_view.png)\n![side section](side_section.png)\n![density](density_vs_height.png)\n")
    return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--simcell", required=True)
    ap.add_argument("--fw-elf", required=True)
    ap.add_argument("--fw-pty", required=True)
    ap.add_argument("--out", default="demo-out")
    ap.add_argument("--crucible", type=float, default=18)
    ap.add_argument("--depth-mm", type=float, default=0, help="crucible depth (0: appendix E)")
    ap.add_argument("--nuggets", type=int, default=4000, help="at most this many individually placed nuggets")
    ap.add_argument("--bed-mm", type=float, default=0, help="the bed's mean level, mm (0: 40 mm, 60 mm for 36\")")
    ap.add_argument("--pebbles-mm", type=float, default=0,
                    help="at the end, small nuggets poured over the whole charge until its mean level rose this much, mm (0: none)")
    ap.add_argument("--live-mm", type=float, default=-1,
                    help="each pour's batch can move the top MM of the charge under its region (0: it lands on the charge made static; -1: the simulator's default)")
    ap.add_argument("--pebbles-live-mm", type=float, default=-1, help="the same for the pebbles (-1: as --live-mm)")
    ap.add_argument("--ring", type=int, default=0, help="wall nuggets per ring (0: from the circumference)")
    ap.add_argument("--crown", type=int, default=0, help="at most this many crown nuggets (0: until the crown is full, 5 nuggets in a row rejected by the virtual crown)")
    ap.add_argument("--speed", type=float, default=200, help="NGA carry speed, mm/s (1 mm per frame at 200 fps)")
    ap.add_argument("--fps", type=float, default=200)
    ap.add_argument("--baud", type=int, default=115200,
                    help="racsd's serial_baud, the controller's link speed (FRAME records per second it can carry: ~500 at 115200)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dh", type=float, default=25, help="the packer's stability parameter dh, mm")
    ap.add_argument("--simcell-arg", action="append", default=[], help="extra racs-simcell option (repeatable), e.g. --simcell-arg=--sga-px-scale=0.5")
    ap.add_argument("--annulus", type=float, default=100, help="racsd's pack_annulus_mm (the packed outer annulus), mm")
    ap.add_argument("--pack-trials", type=int, default=0,
                    help="racsd's pack_trials: settle the packer's N best candidates on racsd's map in a rigid-body "
                         "trial and place the one predicted to rest as planned (0: plan only)")
    ap.add_argument("--max-rejects", type=int, default=400, help="stop after this many rejections")
    ap.add_argument("--figure", default="", help="also write the three figures side by side into this PNG")
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--shake-s", type=float, default=3,
                    help="shake the finished charge this long for shaken_density_pct (0: not shaken, null in the summary)")
    ap.add_argument("--reference-level-mm", type=float, default=0,
                    help="shaken_density_pct from the same population poured to this level in a crucible of its own and "
                         "shaken beside the charge (racs-simcell --reference-level-mm), instead of shaking the charge (--shake-s 0)")
    ap.add_argument("--prefill-mm", type=float, default=0,
                    help="pour the charge in bulk up to this level before placing (reaches the crown in minutes; not the §1.2 rings)")
    ap.add_argument("--global-cell-mm", type=float, default=0, help="racsd's sga_global_cell_mm (0: its default, 15)")
    ap.add_argument("--sync-put", action="store_true",
                    help="wait for each placement to settle before fetching the next nugget (default: fetch and scan "
                         "the next one during the settle)")
    ap.add_argument("--fail-camera-after", type=int, default=-1,
                    help="fault injection: stop the camera before the SGA once this many nuggets are placed (tests the report of a failed run)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    run_dir = os.path.join(a.out, "run")
    if os.path.exists(run_dir):
        import shutil
        shutil.rmtree(run_dir)
    cfg = os.path.join(a.out, "simcell.yml")
    with open(cfg, "w") as f:
        # The packer may build the crown up to 3" above the lip; the procedure itself
        # switches from rings to the crown 10 cm below the rim (§1.2).
        # dh: the thesis simulates its stability parameter as 2 mm on a virtual flat
        # ground; over a real bulk bed the lowest 19 mm sector is a gap down to the
        # floor between small nuggets, so a physical cell needs dh of about a bed
        # nugget's size or every nugget is rejected (docs/demo.md).
        f.write("%%YAML:1.0\n---\nrim_margin_mm: -76.0\npack_dh_mm: %.1f\npack_annulus_mm: %.1f\n" % (a.dh, a.annulus))
        if a.baud != 115200:
            f.write("serial_baud: %d\n" % a.baud)
        if a.global_cell_mm > 0:
            f.write("sga_global_cell_mm: %.1f\n" % a.global_cell_mm)
        if a.pack_trials:
            f.write("pack_trials: %d\n" % a.pack_trials)
    cmd = [a.simcell, "--fw-elf", a.fw_elf, "--fw-pty", a.fw_pty, "--crucible", str(a.crucible),
           "--fps", str(a.fps), "--seed", str(a.seed), "-r", run_dir, "-c", cfg]
    if a.depth_mm:
        cmd += ["--depth-mm", str(a.depth_mm)]
    if a.reference_level_mm > 0:
        cmd += ["--reference-level-mm", str(a.reference_level_mm)]
    for x in a.simcell_arg:
        cmd += x.split("=", 1) if x.startswith("--") and "=" in x else [x]
    # SIGTERM like Ctrl-C: the finally below stops racs-simcell (and with it the firmware).
    import signal

    class Terminated(Exception):
        pass

    def on_term(*_):
        raise Terminated("stopped by SIGTERM")
    signal.signal(signal.SIGTERM, on_term)
    err = open(os.path.join(a.out, "simcell.log"), "w")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, text=True)
    t0 = time.time()
    error = None
    try:
        first = proc.stdout.readline()
        if "listening" not in first:
            raise RuntimeError("racs-simcell did not start (see %s/simcell.log)" % a.out)
        info = fields(first.replace("racs-simcell listening", "X"))
        if not a.quiet:
            print("cell up: %s" % first.strip(), file=sys.stderr)
        cell = Cell(int(info["port"]), int(info["sim_port"]))
        log, acc = [], {}
        try:
            charge(cell, a, log, acc)
        except (Exception, KeyboardInterrupt) as e:   # report what was charged so far, then fail
            error = "%s: %s" % (type(e).__name__, e)
            if not a.quiet:
                sys.stderr.write("\nrun stopped: %s\n" % error)
            if "st" not in acc:
                raise
            # The error may have cut a command short: its reply would still be
            # on the old connections and answer the next request. Fresh ones.
            # (The sim port serves one connection at a time: close the old first.)
            try:
                cell.r.close()
                cell.sim.close()
                cell = Cell(int(info["port"]), int(info["sim_port"]))
            except Exception as e2:
                error += " (and reconnecting failed: %s)" % e2
        try:
            status = cell.r.cmd("STATUS")
        except Exception as e:                  # racsd itself may be what failed
            status = "unavailable: %s" % e
        world_dir = os.path.join(a.out, "world")
        cell.arm("DUMP dir=%s" % os.path.abspath(world_dir))
        pairing = {k: int(v) for k, v in cell.arm("LINK").items()}
        shaken, shaken_ref = None, None
        try:
            if a.shake_s > 0 and error is None:      # after the dump: the figures are of the charge as charged
                shaken = float(cell.arm("SHAKE seconds=%g" % a.shake_s)["density_pct"])
                shaken_ref = {"of": "the charge itself", "shake_s": a.shake_s}
            elif a.reference_level_mm > 0 and error is None:
                # the reference's process may still be pouring and shaking (a 36"
                # crucible to 300 mm: ~20 min of a core); racs-simcell waits up to an hour
                cell.sim.settimeout(3700)
                ref = cell.arm("REFERENCE")
                shaken = float(ref["shaken_pct"])
                shaken_ref = {"of": "the same population poured into the same crucible up to level_mm, then shaken",
                              "level_mm": float(ref["level_mm"]), "nuggets": int(ref["nuggets"]),
                              "poured_pct": float(ref["poured_pct"]), "shake_s": float(ref["shake_s"]),
                              "cpu_s": float(ref["cpu_s"])}
        except Exception as e:                  # the charge is reported all the same, without its reference
            shaken_ref = {"error": "%s: %s" % (type(e).__name__, e)}
            if not a.quiet:
                sys.stderr.write("\nno shaken reference: %s\n" % shaken_ref["error"])
        print("pairing: %(frames)d camera frames paired with their FRAME record over %(scans)d scans, "
              "%(lost)d without one (lost on the link), %(before_scan)d before their scan's index frame, "
              "%(held)d at a held position, %(pairing_errors)d scans refused for a mismatch, "
              "%(unpaired_refusals)d for too many lost records; link: %(retries)d retries, "
              "%(corrupt)d corrupt frames, %(resets)d controller resets" % pairing, file=sys.stderr)
        summary = report(a, a.out, acc["st"], acc["cycles"], acc["placements"], acc["puts"], status, world_dir,
                         run_dir, time.time() - t0, error, pairing, shaken, shaken_ref)
        json.dump(log, open(os.path.join(a.out, "events.json"), "w"), indent=0)
        if error is None:
            cell.r.cmd("QUIT")
            cell.sim.cmd("STOP")
        else:
            proc.terminate()
    finally:
        if sys.exc_info()[0] is not None:
            proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.terminate()
            proc.wait(timeout=10)
    print("report: %s" % os.path.abspath(os.path.join(a.out, "report.md")))
    if error is not None:
        print("run stopped after %d placed, %d rejected (phase %s): %s" % (
            summary["nuggets_placed"], summary["nuggets_rejected"], summary["phase_reached"], error))
        return 1
    ok = summary["planned_placements"] == summary["executed_placements"] == summary["racsd_placement_files"] == summary["nuggets_placed"]
    print("density %.1f %% (human %.1f %%), %d placed, %d rejected, %d bulk fills, cycle %.2f s median "
          "(scan %.2f, extraction %.3f, planning %.4f)" % (
              summary["density_pct"], summary["human_baseline_pct"], summary["nuggets_placed"],
              summary["nuggets_rejected"], summary["bulk_fills"], summary["cycle_s_median"],
              summary["scan_s_median"], summary["extraction_s_median"], summary["planning_s_median"]))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
