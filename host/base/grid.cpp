#include "base/grid.h"

#include <racs/common.h>
#include <racs/gridio.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace racs {

bool Grid::operator==(const Grid &o) const
{
    if (cols != o.cols || rows != o.rows || cell_mm != o.cell_mm || x0_mm != o.x0_mm || y0_mm != o.y0_mm)
        return false;
    for (size_t i = 0; i < z.size(); i++) {
        if (std::isnan(z[i]) != std::isnan(o.z[i])) return false;
        if (!std::isnan(z[i]) && z[i] != o.z[i]) return false;
    }
    return true;
}

namespace {

std::string status(int rc) { return std::string(racs_strerror(rc)) + " (" + racs_status_name(rc) + ")"; }

// A failed libracs file write: its status and, for an I/O error, the system's
// reason (a full disk, a file size limit), which is what an operator acts on.
std::string write_failure(int rc, int err)
{
    std::string m = status(rc);
    if (rc == RACS_EIO && err != 0) m += ": " + std::string(strerror(err));
    return m;
}

std::string slurp(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// A private scratch folder for libracs' file writer; removed with its files.
struct Scratch {
    std::string dir;
    Scratch()
    {
        char t[] = "/tmp/racs-grid-XXXXXX";
        if (!mkdtemp(t)) throw std::runtime_error(std::string("cannot make a scratch folder: ") + strerror(errno));
        dir = t;
    }
    ~Scratch()
    {
        for (const char *f : {"/g.npy", "/g.npy.json"}) unlink((dir + f).c_str());
        rmdir(dir.c_str());
    }
};

}  // namespace

GridFiles grid_to_npy(const Grid &g)
{
    if (g.empty()) throw std::runtime_error("an empty grid has no .npy form");
    Scratch s;
    const std::string p = s.dir + "/g.npy";
    errno = 0;
    const int rc = racs_gridio_write_npy_grid(p.c_str(), g.z.data(), g.cols, g.rows, g.x0_mm, g.y0_mm, g.cell_mm);
    if (rc < 0) throw std::runtime_error("writing a grid as .npy: " + write_failure(rc, errno));
    return {slurp(p), slurp(p + ".json")};
}

std::string array_to_npy(const std::vector<float> &a, int rows, int cols)
{
    if (rows < 0 || cols < 0 || a.size() != size_t(rows) * size_t(cols)) throw std::runtime_error("array_to_npy: shape does not match");
    Scratch s;
    const std::string p = s.dir + "/g.npy";
    const std::vector<double> v(a.begin(), a.end());   // raw peaks are float; libracs' .npy is float64
    errno = 0;
    const int rc = racs_gridio_write_npy(p.c_str(), v.data(), rows, cols);
    if (rc < 0) throw std::runtime_error("writing an array as .npy: " + write_failure(rc, errno));
    return slurp(p);
}

Grid grid_read_npy(const std::string &path)
{
    int nx = 0, ny = 0, rows = 0, cols = 0;
    double meta[5];
    int rc = racs_gridio_read_sidecar((path + ".json").c_str(), &nx, &ny, meta);
    if (rc < 0) throw std::runtime_error(path + ".json: " + status(rc));
    rc = racs_gridio_npy_shape(path.c_str(), &rows, &cols);
    if (rc < 0) throw std::runtime_error(path + ": " + status(rc));
    if (rows != ny || cols != nx || nx <= 0 || ny <= 0 || nx > 100000 || ny > 100000 || !(meta[2] > 0))
        throw std::runtime_error(path + ": its shape does not match its sidecar");
    Grid g(nx, ny, meta[2]);
    rc = racs_gridio_read_npy(path.c_str(), g.z.data(), rows, cols);
    if (rc < 0) throw std::runtime_error(path + ": " + status(rc));
    g.x0_mm = meta[0];
    g.y0_mm = meta[1];
    return g;
}

}  // namespace racs
