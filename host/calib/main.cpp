// racs-calib - calibration for a RACS cell. Results are OpenCV FileStorage
// YAML files that racsd reads (nga_intrinsics, sga_intrinsics, *_to_robot).
#include "intrinsics.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace {
const char kUsage[] =
    "usage: racs-calib COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  intrinsics   camera matrix and distortion from chessboard images (OpenCV)\n"
    "      --images DIR        folder of images (jpg, png, bmp, tif, pgm), sorted by name\n"
    "      --board WxH         inner corners (default 9x6)\n"
    "      --square MM         square size (default 25)\n"
    "      --window N          cornerSubPix half-window (default 11, as OpenCV's sample)\n"
    "      --free-aspect       estimate fx and fy separately (default: fx = fy)\n"
    "      --decimate N        use every Nth image (default 1)\n"
    "      --out FILE          output YAML (default intrinsics.yml)\n"
    "\n"
    "  -h, --help   this text\n";

int cmd_intrinsics(int argc, char **argv)
{
    racs::IntrinsicsOptions o;
    std::string dir, out = "intrinsics.yml";
    for (int i = 0; i < argc; i++) {
        std::string a = argv[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
            return argv[++i];
        };
        if (a == "--images") dir = val();
        else if (a == "--out") out = val();
        else if (a == "--square") o.square_mm = std::stod(val());
        else if (a == "--window") o.subpix_half_window = std::stoi(val());
        else if (a == "--decimate") o.decimate = std::stoi(val());
        else if (a == "--free-aspect") o.fix_aspect_ratio = false;
        else if (a == "--board") {
            std::string v = val();
            if (sscanf(v.c_str(), "%dx%d", &o.board.width, &o.board.height) != 2)
                throw std::runtime_error("--board wants WxH, e.g. 9x6");
        } else throw std::runtime_error("unknown option '" + a + "' for intrinsics");
    }
    if (dir.empty()) throw std::runtime_error("intrinsics needs --images DIR");
    auto files = racs::list_images(dir);
    if (files.empty()) throw std::runtime_error("no images in '" + dir + "'");
    racs::Intrinsics r = racs::calibrate_intrinsics(files, o);
    racs::write_intrinsics(out, r, o);
    printf("views used %zu of %zu (skipped: %zu)\n", r.used.size(), files.size(), r.skipped.size());
    printf("fx %.4f  fy %.4f  cx %.4f  cy %.4f  px\n", r.camera_matrix.at<double>(0, 0),
           r.camera_matrix.at<double>(1, 1), r.camera_matrix.at<double>(0, 2), r.camera_matrix.at<double>(1, 2));
    printf("distortion k1 %.5f k2 %.5f p1 %.6f p2 %.6f k3 %.5f\n", r.dist_coeffs.at<double>(0),
           r.dist_coeffs.at<double>(1), r.dist_coeffs.at<double>(2), r.dist_coeffs.at<double>(3),
           r.dist_coeffs.at<double>(4));
    printf("reprojection RMS %.4f px\nwrote %s\n", r.rms_px, out.c_str());
    return 0;
}
}  // namespace

int main(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
        fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    try {
        if (!strcmp(argv[1], "intrinsics")) return cmd_intrinsics(argc - 2, argv + 2);
        fprintf(stderr, "racs-calib: unknown command '%s' (see racs-calib --help)\n", argv[1]);
        return 2;
    } catch (const std::exception &e) {
        fprintf(stderr, "racs-calib: %s\n", e.what());
        return 1;
    }
}
