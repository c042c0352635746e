// GenICam cameras through Aravis (vision/camera_aravis): Aravis' own simulated
// GigE Vision camera (arv-fake-gv-camera-0.8), started and stopped here on
// 127.0.0.1, opened through open_camera("aravis:...") like racsd opens one.
// The frames' size and pixel format, the camera's timestamps (increasing, on the
// frame rate's grid) and frame numbers, and the errors an integrator meets: no
// such camera, a pixel format it does not offer or racs does not read, a
// camera without a strobe line, a misspelt option; and the strobe line's
// setup (LineSelector, LineMode, LineSource) on a fake camera given those
// features; the camera gate from chunk data (ChunkLineStatusAll) on the
// test's own GigE Vision device (gev_vsync_camera), and its refusal on a
// camera without chunks.
//
// GigE Vision's control port is fixed (UDP 3956), so two fake cameras on one
// loopback would collide: ctest runs this in a network namespace of its own
// (`unshare -n`, tests/host/CMakeLists.txt), where 127.0.0.1 is ours alone.
#include "vision/camera.h"
#include "host_check.h"

#include <arv.h>

#include <csignal>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <string>
#include <thread>
#include <vector>

namespace {
const char *kSerial = "RACS01";
const std::string kDevice = std::string("Aravis-Fake-") + kSerial;

// The fake camera with serial `serial`; with `genicam`, it describes itself by that XML file.
pid_t start_fake_camera(const char *serial = kSerial, const std::string &genicam = "")
{
    const char *bin = getenv("RACS_ARV_FAKE_GV_CAMERA");
    if (!bin) bin = "arv-fake-gv-camera-0.8";
    const pid_t pid = fork();
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);   // never outlives the test
        if (genicam.empty()) execlp(bin, bin, "-i", "127.0.0.1", "-s", serial, (char *)nullptr);
        else execlp(bin, bin, "-i", "127.0.0.1", "-s", serial, "-g", genicam.c_str(), (char *)nullptr);
        fprintf(stderr, "cannot run %s (aravis-tools, scripts/deps.sh)\n", bin);
        _exit(127);
    }
    return pid;
}

// Waits until the fake camera answers discovery (it binds its port at start).
bool wait_for_camera(pid_t pid, const std::string &device = kDevice)
{
    for (int i = 0; i < 100; i++) {
        int st;
        if (waitpid(pid, &st, WNOHANG) == pid) return false;
        arv_update_device_list();
        for (unsigned d = 0; d < arv_get_n_devices(); d++)
            if (device == arv_get_device_id(d)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
}

// The error an integrator reads (printed, so the log shows it whole).
std::string open_error(const std::string &spec)
{
    try {
        racs::open_camera(spec, racs::CameraTag::sga, -1, 20);
    } catch (const std::exception &e) {
        printf("%s\n  -> %s\n", spec.c_str(), e.what());
        return e.what();
    }
    return "";
}

bool has(const std::string &s, const char *part) { return s.find(part) != std::string::npos; }

// The fake camera has no digital I/O. A camera's strobe output is set through
// the SFNC features LineSelector, LineMode and LineSource; these declare them
// on spare registers of the fake camera's memory (which stores whatever is
// written there), one register per line, so that racs' strobe setup can be
// read back. They do not make the fake camera strobe anything.
// One per-line feature: an enumeration of `entries` (values 0, 1, ...) on a
// register at `address` + 4 x the selected line.
std::string line_feature(const std::string &name, const char *address, std::initializer_list<const char *> entries)
{
    std::string x = "<Enumeration Name=\"" + name + "\" NameSpace=\"Standard\">";
    int v = 0;
    for (const char *e : entries)
        x += std::string("<EnumEntry Name=\"") + e + "\" NameSpace=\"Standard\"><Value>" + std::to_string(v++) + "</Value></EnumEntry>";
    x += "<pValue>" + name + "Register</pValue></Enumeration>\n";
    x += "<IntReg Name=\"" + name + "Register\" NameSpace=\"Custom\"><Address>" + address +
         "</Address><pIndex Offset=\"0x4\">LineSelectorInteger</pIndex><Length>4</Length><AccessMode>RW</AccessMode>"
         "<pPort>Device</pPort><Sign>Unsigned</Sign><Endianess>BigEndian</Endianess></IntReg>\n";
    return x;
}

std::string line_features()
{
    return "<Enumeration Name=\"LineSelector\" NameSpace=\"Standard\">"
           "<EnumEntry Name=\"Line1\" NameSpace=\"Standard\"><Value>0</Value></EnumEntry>"
           "<EnumEntry Name=\"Line2\" NameSpace=\"Standard\"><Value>1</Value></EnumEntry>"
           "<pValue>LineSelectorInteger</pValue></Enumeration>\n"
           "<Integer Name=\"LineSelectorInteger\" NameSpace=\"Custom\"><Value>0</Value></Integer>\n" +
           line_feature("LineMode", "0x8000", {"Input", "Output"}) +
           line_feature("LineSource", "0x8010", {"Off", "ExposureActive", "FrameActive"});
}

// The device, or nullptr with the reason on stderr.
ArvDevice *open_device(const std::string &device)
{
    GError *e = nullptr;
    ArvDevice *d = arv_open_device(device.c_str(), &e);
    if (!d) fprintf(stderr, "cannot open %s: %s\n", device.c_str(), e ? e->message : "?");
    g_clear_error(&e);
    return d;
}

// The running camera's own GenICam XML with line_features() added, in a file.
std::string xml_with_lines(const std::string &device)
{
    ArvDevice *d = open_device(device);
    if (!d) return "";
    size_t n = 0;
    const char *x = arv_device_get_genicam_xml(d, &n);
    std::string xml(x ? x : "", x ? n : 0);
    g_object_unref(d);
    const size_t at = xml.find("<Port Name=\"Device\"");
    if (at == std::string::npos) return "";
    xml.insert(at, line_features());
    const std::string path = temp_dir("arv") + "/fake-camera-lines.xml";
    FILE *f = fopen(path.c_str(), "w");
    if (!f) return "";
    fwrite(xml.data(), 1, xml.size(), f);
    fclose(f);
    return path;
}

// LineMode and LineSource of one line, as the camera holds them ("Mode/Source").
std::string line_setup(const std::string &device, const char *line)
{
    ArvDevice *d = open_device(device);
    if (!d) return "cannot open " + device;
    GError *e = nullptr;
    arv_device_set_string_feature_value(d, "LineSelector", line, &e);
    const char *mode = e ? nullptr : arv_device_get_string_feature_value(d, "LineMode", &e);
    std::string out = mode ? mode : "?";
    const char *src = e ? nullptr : arv_device_get_string_feature_value(d, "LineSource", &e);
    out += std::string("/") + (src ? src : "?");
    if (e) out += std::string(" (") + e->message + ")";
    g_clear_error(&e);
    g_object_unref(d);
    return out;
}

// Grabs n frames at `rate` and checks them; returns the frames' timestamps.
std::vector<double> grab_frames(const std::string &spec, int channel, double rate, int n, std::vector<long> *indices = nullptr)
{
    std::vector<double> ts;
    auto cam = racs::open_camera(spec, racs::CameraTag::sga, channel, rate);
    CHECK_MSG(has(cam->describe(), "SGA aravis:") && has(cam->describe(), "Aravis Fake"), "%s", cam->describe().c_str());
    racs::Frame f;
    long last_index = -1;
    for (int i = 0; i < n && cam->grab(f); i++) {
        CHECK_MSG(f.gray.type() == CV_8UC1 && f.gray.cols == 512 && f.gray.rows == 512, "frame %d: %dx%d type %d", i,
                  f.gray.cols, f.gray.rows, f.gray.type());
        CHECK(f.tag == racs::CameraTag::sga);
        CHECK_MSG(f.index > last_index, "frame numbers %ld after %ld", f.index, last_index);
        CHECK_MSG(ts.empty() || f.t_s > ts.back(), "timestamp %.6f after %.6f", f.t_s, ts.back());
        last_index = f.index;
        ts.push_back(f.t_s);
        if (indices) indices->push_back(f.index);
    }
    CHECK_MSG(int(ts.size()) == n, "%zu of %d frames", ts.size(), n);
    return ts;
}
// The camera gate through chunk data: gev_vsync_camera (the device of
// racsd's aravis: test) turns each line of its feed, written here, into an
// exposure with the gate's level in ChunkLineStatusAll, stamped with the
// line's time in its own clock (+1000 s). Frame.gate and t_s must be the feed's,
// frame by frame; the gated frames show the device's images in order.
void check_gate_camera()
{
    const char *bin = getenv("RACS_GEV_VSYNC_CAMERA");
    CHECK_MSG(bin, "RACS_GEV_VSYNC_CAMERA must name the gev_vsync_camera program (CTest sets it)");
    if (!bin) return;
    const std::string dir = temp_dir("gev");
    for (int i = 0; i < 3; i++)
        cv::imwrite(dir + "/frame_00000" + std::to_string(i) + ".png", cv::Mat(40, 60, CV_8UC1, cv::Scalar(10 * (i + 1))));
    int feed[2];
    CHECK(pipe(feed) == 0);
    const pid_t dev = fork();
    if (dev == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        close(feed[1]);
        execl(bin, bin, std::to_string(feed[0]).c_str(), "--gate-line", "2", ("127.0.0.1=" + dir).c_str(), (char *)nullptr);
        _exit(127);
    }
    close(feed[0]);
    // edge k at 0.01 k s; once the camera is open (acquiring), the gate high at
    // edges 10 k + (5..7), so that the first gated edge the device sees while
    // acquiring starts a run
    std::atomic<bool> stop{false};
    std::atomic<long> gate_from{1L << 40};
    auto gate_at = [&](long k) { return k >= gate_from && k % 10 >= 5 && k % 10 <= 7; };
    std::atomic<long> edge{0};
    std::thread writer([&] {
        for (long k = 0; !stop; k++, edge = k) {
            char line[80];
            const int n = snprintf(line, sizeof line, "V %ld %.7f 100 200 %d\n", k, 0.01 * double(k), gate_at(k) ? 1 : 0);
            if (write(feed[1], line, size_t(n)) != n) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    });
    const std::string id = "Aravis-Fake-RACSCAM1";
    if (wait_for_camera(dev, id)) {
        auto cam = racs::open_camera("aravis:" + id + "?gate=Line2&timeout_ms=10000", racs::CameraTag::sga, -1, 100);
        gate_from = (edge / 10 + 5) * 10;   // a whole gate run, 0.4 s on, even if this thread is late
        racs::Frame f;
        int shown = 0, low = 0;
        long first = -1;   // the device's first gated edge, from the images it showed
        double last = -1;
        for (int i = 0; i < 80 && cam->grab(f); i++) {
            const long k = std::lround((f.t_s - 1000) / 0.01);
            CHECK_MSG(std::fabs(f.t_s - 1000 - 0.01 * double(k)) < 1e-6, "frame %d at %.7f s: not the feed's edge time", i, f.t_s);
            CHECK_MSG(f.t_s > last, "frame %d at %.7f s after %.7f", i, f.t_s, last);
            last = f.t_s;
            CHECK_MSG(f.gate == (gate_at(k) ? 1 : 0), "frame %d (edge %ld): gate %d", i, k, f.gate);
            const double mean = cv::mean(f.gray)[0];
            const long img = std::lround(mean / 10);   // 0 dark, j + 1 the device's image j
            CHECK_MSG(std::fabs(mean - 10.0 * double(img)) < 0.5 && img <= 3, "frame %d: mean %.1f", i, mean);
            if (f.gate == 0) {
                CHECK_MSG(img == 0, "frame %d with the gate low: mean %.1f (dark)", i, mean);
                low++;
            } else if (img > 0) {
                // the k-th gated edge of the acquisition shows image k (a frame lost
                // on the loopback leaves a gap, never a shift)
                if (first < 0) first = k - (img - 1);
                CHECK_MSG(k - first == img - 1, "gated frame at edge %ld shows image %ld, not %ld", k, img - 1, k - first);
                shown++;
            } else {
                CHECK_MSG(first >= 0 && k - first >= 3, "gated frame at edge %ld dark inside the device's images", k);
            }
        }
        CHECK_MSG(shown >= 2 && low >= 10 && first % 10 == 5, "%d images shown, %d gate-low frames, first gated edge %ld", shown, low,
                  first);
    } else {
        CHECK_MSG(false, "gev_vsync_camera did not come up");
    }
    stop = true;
    writer.join();
    close(feed[1]);
    kill(dev, SIGTERM);
    int st = 0;
    waitpid(dev, &st, 0);
}
}  // namespace

int main()
{
    const pid_t fake = start_fake_camera();
    if (!wait_for_camera(fake)) {
        fprintf(stderr, "the fake GigE camera %s did not come up on 127.0.0.1\n", kDevice.c_str());
        kill(fake, SIGKILL);
        return EXIT_FAILURE;
    }

    // Mono8 at 8 Hz, below the fake camera's default rate: the camera's own
    // clock. The fake camera sleeps to the next multiple of its frame period
    // and stamps the frame when it wakes, so two frames never share a period:
    // over n frame numbers its clock advances by at least n - 1 periods less
    // the first frame's wake-up delay (bounded here at a quarter of the span,
    // 0.47 s), whatever the load, and a rate racs did not set (the fake
    // camera's default is 25 Hz) shows as frames too close. A starved fake-camera thread makes
    // frames later, never earlier, so there is no upper bound (on a loaded
    // machine 3 periods a frame were seen); UDP on the loopback loses a frame
    // now and then (a skipped frame number, counted in).
    // (a long grab timeout: a starved fake camera is late, which is not what this checks)
    const std::string spec = "aravis:" + kDevice + "?strobe=none&timeout_ms=10000";
    std::vector<long> idx;
    std::vector<double> ts = grab_frames(spec, -1, 8, 16, &idx);
    if (ts.size() == 16) {
        const double per_frame = (ts.back() - ts.front()) / double(idx.back() - idx.front());
        printf("Mono8 at 8 Hz: %.4f s per frame over frame numbers %ld..%ld\n", per_frame, idx.front(), idx.back());
        CHECK_MSG(per_frame > 0.75 * 0.125, "%.4f s per frame at 8 Hz", per_frame);
    }
    // Mono16 and RGB8 come out 8-bit grey as well (RGB8: the red channel).
    grab_frames(spec + "&pixel=Mono16", -1, 20, 3);
    grab_frames(spec + "&pixel=RGB8", 2, 20, 3);
    // the camera's address opens it too
    grab_frames("aravis:127.0.0.1?strobe=none", -1, 20, 3);

    std::string e = open_error("aravis:No-Such-Camera?strobe=none");
    // (the list of cameras found comes from a discovery broadcast with a short
    // timeout: on a loaded machine the fake camera may answer too late for it)
    CHECK_MSG(has(e, "cannot open GenICam camera 'aravis:No-Such-Camera") && has(e, "not found; cameras found: "), "%s", e.c_str());
    e = open_error(spec + "&pixel=BGR8");
    CHECK_MSG(has(e, "offers no pixel format 'BGR8'") && has(e, "Mono8") && has(e, "Mono16"), "%s", e.c_str());
    e = open_error(spec + "&pixel=Mono12p");
    CHECK_MSG(has(e, "racs reads the pixel formats Mono8, Mono16, RGB8, BGR8, not 'Mono12p'"), "%s", e.c_str());
    e = open_error("aravis:" + kDevice);   // the default strobe line: the fake camera has none
    CHECK_MSG(has(e, "has no LineSelector/LineSource") && has(e, "strobe=none"), "%s", e.c_str());
    e = open_error(spec + "&exposure=10");
    CHECK_MSG(has(e, "unknown option 'exposure=10'"), "%s", e.c_str());
    e = open_error(spec + "&timeout_ms=0");
    CHECK_MSG(has(e, "timeout_ms must be"), "%s", e.c_str());
    e = open_error("aravis:");
    CHECK_MSG(has(e, "must be"), "%s", e.c_str());
    // the camera gate: Aravis' fake camera sends no chunk data, so it cannot report it
    e = open_error(spec + "&gate=Line2");
    CHECK_MSG(has(e, "cannot report the controller's camera gate on Line2") && has(e, "no chunk data") && has(e, "gate=none"),
              "%s", e.c_str());
    e = open_error(spec + "&gate=2");
    CHECK_MSG(has(e, "gate= names the camera's input line") && has(e, "not '2'"), "%s", e.c_str());

    // a camera that stops delivering: grab() reports no frame after timeout_ms
    {
        auto cam = racs::open_camera("aravis:" + kDevice + "?strobe=none&timeout_ms=500", racs::CameraTag::nga, -1, 20);
        racs::Frame f;
        bool first = false;
        for (int i = 0; i < 20 && !first; i++) first = cam->grab(f);   // a loaded machine starts the stream late
        CHECK(first);
        kill(fake, SIGSTOP);
        const auto t0 = std::chrono::steady_clock::now();
        while (cam->grab(f)) {   // the frames already in the stream's buffers, then none
            CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
        }
        kill(fake, SIGCONT);
    }

    // The strobe: a camera with the SFNC line features (the fake camera's XML
    // with line_features()). Opened with the defaults, racs drives Line1 as an
    // output carrying ExposureActive, the exposure strobe the controller's VSYNC
    // input takes; strobe= and strobe_source= choose another line and signal;
    // a line or signal the camera does not have is refused with its list.
    const std::string xml = xml_with_lines(kDevice);
    CHECK_MSG(!xml.empty(), "the fake camera's GenICam XML");
    kill(fake, SIGTERM);
    int st = 0;
    waitpid(fake, &st, 0);
    const char *kLineSerial = "RACS02";
    const std::string lined = std::string("Aravis-Fake-") + kLineSerial;
    const pid_t fake2 = xml.empty() ? -1 : start_fake_camera(kLineSerial, xml);
    if (fake2 > 0 && wait_for_camera(fake2, lined)) {
        CHECK_MSG(line_setup(lined, "Line1") == "Input/Off", "%s", line_setup(lined, "Line1").c_str());
        grab_frames("aravis:" + lined + "?timeout_ms=10000", -1, 20, 3);
        CHECK_MSG(line_setup(lined, "Line1") == "Output/ExposureActive", "%s", line_setup(lined, "Line1").c_str());
        CHECK_MSG(line_setup(lined, "Line2") == "Input/Off", "%s", line_setup(lined, "Line2").c_str());
        grab_frames("aravis:" + lined + "?strobe=Line2&strobe_source=FrameActive&timeout_ms=10000", -1, 20, 3);
        CHECK_MSG(line_setup(lined, "Line2") == "Output/FrameActive", "%s", line_setup(lined, "Line2").c_str());
        e = open_error("aravis:" + lined + "?strobe_source=Strobe");
        CHECK_MSG(has(e, "LineSource has no value 'Strobe' (it has: Off, ExposureActive, FrameActive)"), "%s", e.c_str());
        e = open_error("aravis:" + lined + "?strobe=Line3");
        CHECK_MSG(has(e, "LineSelector has no value 'Line3' (it has: Line1, Line2)"), "%s", e.c_str());
    } else {
        CHECK_MSG(false, "the fake camera with line features (%s) did not come up", xml.c_str());
    }
    if (fake2 > 0) {
        kill(fake2, SIGTERM);
        waitpid(fake2, &st, 0);
    }
    check_gate_camera();
    arv_shutdown();
    return check_exit("host.camera_aravis");
}
