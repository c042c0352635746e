// rundir.h - the run directory: every scan, plan and commanded placement of a
// crucible, each file written atomically (temporary file, fsync, rename, fsync
// of the folder), so a crash leaves either the old or the new file, never half.
//
//   RUN/state.yml                the cell's committed counters and flags
//   RUN/cycles/000007/nga.npy    the nugget's lower surface of cycle 7 (+ nga.npy.json)
//   RUN/cycles/000007/nga_peaks.npy  its raw stripe peaks (frames x columns, NaN = none)
//   RUN/cycles/000007/sga.npy    what the SGA scanned, coarse global or local band (+ sga.npy.json)
// The scans are libracs' .npy grids with their JSON sidecars (racs/gridio.h);
// bindings/python/racs/rundir.py reads a run directory.
//   RUN/cycles/000007/plan.yml, placement.yml
//
// A job of several files commits in one step: each file is first staged beside
// its committed name (NAME.TOKEN.staged, a name no earlier journal holds), then
// state.yml is written with the list of moves (staged -> committed name) as
// its journal: that rename of state.yml is the commit. The moves are applied
// right after, and again by a resume (a move whose source is gone was
// applied). A job that fails before its commit discards what it staged: every
// committed file is byte-identical to before.
//
// Durability is grouped per commit: staging writes without waiting for the
// disk; commit() then makes every staged file, its folder, the folders the
// last apply() renamed in and the new state.yml durable together (their
// fsyncs fall into one journal commit of the file system), renames state.yml
// and fsyncs RUN: two journal commits per job instead of two per file. An
// apply's renames need no fsync of their own before the reply: until the next
// commit replaces state.yml, a resume replays them from its journal, and the
// next commit makes them durable before it does.
#pragma once
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace racs {

class RunDir {
public:
    // Creates the folder (and cycles/) when missing; throws std::runtime_error.
    // Removes NAME.tmp files left in RUN/ and RUN/cycles/*/ by a write that a
    // crash (SIGKILL, power) interrupted: they were never committed.
    explicit RunDir(const std::string &path);
    const std::string &path() const { return path_; }
    int stale_removed() const { return stale_; }   // temporaries removed on opening
    // rel may contain one folder level below RUN (created when missing).
    // Throws std::runtime_error with errno's text (disk full, permissions).
    void write_atomic(const std::string &rel, const std::string &bytes) const;
    // false when the file does not exist; throws on other read errors.
    bool read(const std::string &rel, std::string *out) const;
    bool exists(const std::string &rel) const;
    // Removes a file (and fsyncs its folder); a missing file is not an error.
    void remove(const std::string &rel) const;
    static std::string cycle_file(int cycle, const char *name);  // "cycles/000007/NAME"

    struct Move { std::string from, to; };                // run-directory relative paths
    static constexpr const char *kStagedSuffix = ".staged";
    // Writes rel's new content beside it (rel.TOKEN.staged, not yet durable)
    // and returns that name. Throws std::runtime_error (the file is removed).
    std::string stage(const std::string &rel, const std::string &bytes) const;
    // The commit point: makes everything staged since the last commit durable,
    // then writes rel (state.yml) atomically. Throws std::runtime_error before
    // the rename (nothing committed) or, rarely, after it (see write_atomic).
    void commit(const std::string &rel, const std::string &bytes) const;
    // Renames each from onto to (sources already gone are skipped); the next
    // commit() makes the renames durable.
    void apply(const std::vector<Move> &moves) const;
    // Best effort: unlinks the staged sources of moves that were never committed.
    void discard(const std::vector<Move> &moves) const;
    // Unlinks every *.staged file (after the journal was applied on resume).
    int remove_staged() const;

private:
    void remove_stale_temporaries();
    std::string path_;
    int stale_ = 0;
    // What the next commit must make durable, shared by the copies of this RunDir.
    struct Pending {
        std::mutex mu;
        std::vector<std::string> files;   // staged files written since the last commit
        std::vector<std::string> dirs;    // folders with entries not yet fsynced
        unsigned long staged = 0;         // for unique staged names
    };
    std::shared_ptr<Pending> pending_ = std::make_shared<Pending>();
};

// Writes bytes to path atomically (see above). Throws std::runtime_error.
void write_file_atomic(const std::string &path, const std::string &bytes);

}  // namespace racs
