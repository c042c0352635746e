#include "cell/rundir.h"

#include "base/log.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <stdexcept>
#include <sys/stat.h>
#include <ctime>
#include <unistd.h>

namespace racs {

static std::runtime_error sys_error(const std::string &what, const std::string &path)
{
    return std::runtime_error(what + " '" + path + "': " + strerror(errno));
}

static void fsync_dir(const std::string &dir)
{
    int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd < 0) throw sys_error("cannot open folder", dir);
    int rc = fsync(fd);
    int e = errno;
    close(fd);
    errno = e;
    if (rc != 0) throw sys_error("cannot fsync folder", dir);
}

static void mkdir_p(const std::string &dir)
{
    std::string cur;
    size_t pos = 0;
    while (pos != std::string::npos) {
        pos = dir.find('/', pos + 1);
        cur = dir.substr(0, pos);
        if (cur.empty()) continue;
        if (mkdir(cur.c_str(), 0755) == 0) {
            // A new folder's own entry must reach the disk too, or a crash loses the folder.
            const size_t up = cur.rfind('/');
            fsync_dir(up == std::string::npos ? "." : up == 0 ? "/" : cur.substr(0, up));
        } else if (errno != EEXIST) {
            throw sys_error("cannot create folder", cur);
        }
    }
}

// Writes bytes to path (created or truncated); with `start_writeback` the data
// starts on its way to the disk now, so a later fsync finds it written and the
// file system's journal commit of the first fsync of a group covers the rest.
static void write_file(const std::string &path, const std::string &bytes, bool start_writeback)
{
    int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw sys_error("cannot create", path);
    size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            int e = errno;
            close(fd);
            unlink(path.c_str());
            errno = e ? e : EIO;
            throw sys_error("cannot write", path);
        }
        done += size_t(n);
    }
#ifdef SYNC_FILE_RANGE_WRITE
    if (start_writeback) sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);   // a hint: errors show at fsync
#else
    (void)start_writeback;
#endif
    if (close(fd) != 0) {
        int e = errno;
        unlink(path.c_str());
        errno = e;
        throw sys_error("cannot write", path);
    }
}

static void fsync_file(const std::string &path)
{
    int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw sys_error("cannot open", path);
    int rc = fsync(fd);
    int e = errno;
    close(fd);
    errno = e;
    if (rc != 0) throw sys_error("cannot fsync", path);
}

static std::string dir_of(const std::string &path)
{
    const size_t slash = path.rfind('/');
    return slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
}

void write_file_atomic(const std::string &path, const std::string &bytes)
{
    const std::string tmp = path + ".tmp";
    write_file(tmp, bytes, false);   // removes tmp when it fails
    try {
        fsync_file(tmp);
    } catch (...) {
        unlink(tmp.c_str());
        throw;
    }
    if (rename(tmp.c_str(), path.c_str()) != 0) {
        int e = errno;
        unlink(tmp.c_str());
        errno = e;
        throw sys_error("cannot rename into", path);
    }
    // The rename is the commit: from here the new file is the file. A failed
    // fsync of the folder leaves it committed but maybe not yet durable, which
    // a later fsync of the same folder (the next write) settles.
    try {
        fsync_dir(dir_of(path));
    } catch (const std::exception &e) {
        fprintf(stderr, "racs: %s (the file is written)\n", e.what());
    }
}

RunDir::RunDir(const std::string &path) : path_(path)
{
    while (path_.size() > 1 && path_.back() == '/') path_.pop_back();
    mkdir_p(path_ + "/cycles");
    remove_stale_temporaries();
}

static bool ends_with(const char *name, const char *suffix)
{
    const size_t n = strlen(name), k = strlen(suffix);
    return n > k && strcmp(name + n - k, suffix) == 0;
}

// Unlinks DIR/*SUFFIX; returns how many (the folder is fsynced when any went).
static int remove_suffix_in(const std::string &dir, const char *suffix)
{
    DIR *d = opendir(dir.c_str());
    if (!d) return 0;
    int n = 0;
    while (const dirent *e = readdir(d))
        if (ends_with(e->d_name, suffix) && unlink((dir + "/" + e->d_name).c_str()) == 0) n++;
    closedir(d);
    if (n) fsync_dir(dir);
    return n;
}

static int remove_everywhere(const std::string &root, const char *suffix)
{
    int n = remove_suffix_in(root, suffix);
    const std::string cyc = root + "/cycles";
    DIR *d = opendir(cyc.c_str());
    if (!d) return n;
    while (const dirent *e = readdir(d))
        if (e->d_name[0] != '.') n += remove_suffix_in(cyc + "/" + e->d_name, suffix);
    closedir(d);
    return n;
}

void RunDir::remove_stale_temporaries() { stale_ = remove_everywhere(path_, ".tmp"); }

int RunDir::remove_staged() const { return remove_everywhere(path_, kStagedSuffix); }

static void add_once(std::vector<std::string> &v, const std::string &s)
{
    if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

std::string RunDir::stage(const std::string &rel, const std::string &bytes) const
{
    // A name of its own: the journal of the committed state.yml (maybe not yet
    // applied, maybe written by an earlier racsd) never names this file.
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    char token[48];
    {
        std::lock_guard<std::mutex> lk(pending_->mu);
        snprintf(token, sizeof token, ".%llx%lx", (unsigned long long)ts.tv_sec * 1000000000ULL + (unsigned long long)ts.tv_nsec,
                 pending_->staged++);
    }
    const std::string staged = rel + token + kStagedSuffix, full = path_ + "/" + staged;
    mkdir_p(dir_of(full));
    write_file(full, bytes, true);
    std::lock_guard<std::mutex> lk(pending_->mu);
    pending_->files.push_back(full);
    add_once(pending_->dirs, dir_of(full));
    return staged;
}

void RunDir::commit(const std::string &rel, const std::string &bytes) const
{
    const std::string full = path_ + "/" + rel, tmp = full + ".tmp";
    std::lock_guard<std::mutex> lk(pending_->mu);
    const auto t0 = std::chrono::steady_clock::now();
    const size_t files = pending_->files.size(), dirs = pending_->dirs.size();
    write_file(tmp, bytes, true);
    try {
        // Files first, then folders: by the first fsync the file system has
        // every one of these changes in its journal, so the rest find them on
        // the disk already.
        for (const std::string &f : pending_->files) fsync_file(f);
        fsync_file(tmp);
        for (const std::string &d : pending_->dirs) fsync_dir(d);
    } catch (...) {
        unlink(tmp.c_str());
        throw;
    }
    if (rename(tmp.c_str(), full.c_str()) != 0) {
        int e = errno;
        unlink(tmp.c_str());
        errno = e;
        throw sys_error("cannot rename into", full);
    }
    pending_->files.clear();
    pending_->dirs.clear();
    // Committed; durable with this fsync (a failure is settled by the next one, as in write_file_atomic).
    try {
        fsync_dir(dir_of(full));
    } catch (const std::exception &e) {
        fprintf(stderr, "racs: %s (the file is written)\n", e.what());
        pending_->dirs.push_back(dir_of(full));
    }
    RLOG_DEBUG("run dir: %s committed with %zu staged files and %zu folders in %.2f ms", rel.c_str(), files, dirs,
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

void RunDir::apply(const std::vector<Move> &moves) const
{
    std::lock_guard<std::mutex> lk(pending_->mu);
    for (const Move &m : moves) {
        const std::string from = path_ + "/" + m.from, to = path_ + "/" + m.to;
        if (rename(from.c_str(), to.c_str()) != 0) {
            if (errno == ENOENT) continue;   // applied before (a resume replays the journal)
            throw sys_error("cannot rename into", to);
        }
        add_once(pending_->dirs, dir_of(to));   // durable with the next commit; until then the journal replays it
    }
}

void RunDir::discard(const std::vector<Move> &moves) const
{
    std::lock_guard<std::mutex> lk(pending_->mu);
    for (const Move &m : moves)
        if (m.from.size() > strlen(kStagedSuffix) && ends_with(m.from.c_str(), kStagedSuffix)) {
            const std::string full = path_ + "/" + m.from;
            unlink(full.c_str());
            pending_->files.erase(std::remove(pending_->files.begin(), pending_->files.end(), full), pending_->files.end());
        }
}

void RunDir::write_atomic(const std::string &rel, const std::string &bytes) const
{
    const std::string full = path_ + "/" + rel;
    size_t slash = full.rfind('/');
    mkdir_p(full.substr(0, slash));
    write_file_atomic(full, bytes);
}

bool RunDir::read(const std::string &rel, std::string *out) const
{
    const std::string full = path_ + "/" + rel;
    FILE *f = fopen(full.c_str(), "rb");
    if (!f) {
        if (errno == ENOENT) return false;
        throw sys_error("cannot read", full);
    }
    out->clear();
    char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) out->append(buf, n);
    bool err = ferror(f);
    fclose(f);
    if (err) throw sys_error("cannot read", full);
    return true;
}

bool RunDir::exists(const std::string &rel) const
{
    struct stat st;
    return stat((path_ + "/" + rel).c_str(), &st) == 0;
}

void RunDir::remove(const std::string &rel) const
{
    const std::string full = path_ + "/" + rel;
    if (unlink(full.c_str()) != 0) {
        if (errno == ENOENT) return;
        throw sys_error("cannot remove", full);
    }
    fsync_dir(full.substr(0, full.rfind('/')));
}

std::string RunDir::cycle_file(int cycle, const char *name)
{
    char b[64];
    snprintf(b, sizeof b, "cycles/%06d/", cycle);
    return std::string(b) + name;
}

}  // namespace racs
