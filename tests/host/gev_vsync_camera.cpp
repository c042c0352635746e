// gev_vsync_camera - GigE Vision cameras on the loopback whose exposures are
// the simulated controller's VSYNC edges, for racsd's `aravis:` test
// (test_racsd_hw_aravis.py) and host.camera_aravis.
//
//   gev_vsync_camera FEED_FD [--gate-line N] [--clock-rate R] ADDRESS=FRAMES_DIR...
//   one camera per ADDRESS (127.0.0.1, 127.0.0.2, ...: GVCP's port is fixed,
//   so one camera per address), serial RACSCAM1, RACSCAM2, ...; prints
//   "CAMERA ADDRESS DEVICE_ID" for each once it answers on GVCP; stops at the
//   end of FEED (fw_pty gone), on SIGTERM, or when its parent dies.
//
// In a cell the camera free-runs and its exposure strobe is the scanner
// controller's VSYNC input. In the simulation the controller's clock is
// simavr's, which falls behind a loaded machine, so the camera's exposure
// clock lives there too: fw_pty pulses VSYNC at the frame rate and writes one
// line per edge to FEED (fw_pty.c: "V edge t_s word_a word_b gate"); each
// line is one exposure of each camera that is acquiring (the cell's cameras
// share the VSYNC), stamped with the edge's time in the
// camera's own clock (simulated time plus an offset of 1000 s: the two clocks
// share nothing but their rate), and carrying the camera gate's level at the
// edge in its chunk data, as a camera whose input line N (default 2)
// is wired to the board's CAMERA_GATE reports it (SFNC ChunkLineStatusAll).
// While the gate is low the image is dark (no laser); from the first gated
// edge of an acquisition on, the k-th gated edge shows FRAMES_DIR's k-th image
// (hw_scene's rendering of the program's k-th frame). --clock-rate (default
// 1) scales the cameras' clock: 1.25 is a camera whose clock or frame rate is
// not the controller's, which racs must refuse.
//
// Aravis' simulated camera (ArvGvFakeCamera, the one arv-fake-gv-camera-0.8
// runs) answers discovery and the register protocol (GVCP) and holds the
// registers; its own frame thread free-runs on the host's clock and sends no
// chunk data, so this program keeps that thread idle (its frame-start trigger
// is on, with a source nothing fires; the TriggerMode feature racs clears is
// moved to a spare register) and sends the stream (GVSP) itself, to the
// address and with the packet size the host set: leader, image packets and
// trailer, payload type 0x4001 (GigE Vision 2.0 image with extended chunks:
// Aravis 0.8 reads it as an image whose buffer has chunks) with two chunks, the
// image and ChunkLineStatusAll. Nothing between this device and the cell is replaced:
// racsd opens it with its production camera_aravis and pairs it with the
// production FramePairer.
#include <arv.h>
#include <opencv2/imgcodecs.hpp>

#include <arpa/inet.h>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

namespace {

// Registers of ArvFakeCamera's memory (arvfakecamera.h; the GigE Vision
// bootstrap registers of the stream channel).
const guint32 kTriggerModeFrameStart = 0x300, kTriggerSourceFrameStart = 0x304;
const guint32 kSpareTriggerMode = 0x9000;   // where the TriggerMode feature points instead
const guint32 kChunkModeActive = 0x9100, kChunkSelector = 0x9104, kChunkEnable = 0x9108;
const guint32 kStreamPort = 0x0d00, kStreamPacketSize = 0x0d04;
const guint32 kHeartbeatTimeout = 0x0938;   // GigE Vision bootstrap register, ms
const guint32 kChunkIdImage = 0x1, kChunkIdLineStatusAll = 0x5241;   // "RA"
const guint64 kClockOffsetNs = 1000000000000ull;

volatile sig_atomic_t g_stop = 0;
void on_term(int) { g_stop = 1; }

std::string replace_once(std::string s, const std::string &from, const std::string &to)
{
    const size_t at = s.find(from);
    if (at == std::string::npos) {
        fprintf(stderr, "gev_vsync_camera: the fake camera's XML has no '%s'\n", from.c_str());
        exit(1);
    }
    return s.replace(at, from.size(), to);
}

std::string reg(const char *name, guint32 address, const char *access = "RW", const char *port = "Device")
{
    char x[512];
    snprintf(x, sizeof x,
             "<IntReg Name=\"%s\" NameSpace=\"Custom\"><Address>0x%x</Address><Length>4</Length><AccessMode>%s</AccessMode>"
             "<pPort>%s</pPort><Sign>Unsigned</Sign><Endianess>BigEndian</Endianess></IntReg>\n",
             name, address, access, port);
    return x;
}

// The fake camera's own description, with the SFNC features this camera adds:
// the strobe line's setup (racs sets LineSelector/LineMode/LineSource), chunk
// mode with the one chunk it has, and a PayloadSize that counts the chunks.
std::string camera_xml()
{
    ArvFakeCamera *probe = arv_fake_camera_new("probe");
    size_t n = 0;
    const char *x = arv_fake_camera_get_genicam_xml(probe, &n);
    std::string xml(x, n);
    g_object_unref(probe);
    // racs' arv_camera_clear_triggers writes TriggerMode = Off: it lands on a spare register
    xml = replace_once(xml, "<Address>0x300</Address>", "<Address>0x9000</Address>");
    xml = replace_once(xml, "<Formula>WIDTH * HEIGHT * ((PIXELFORMAT>>16)&amp;0xFF) / 8</Formula>",
                       "<pVariable Name=\"CHUNKS\">ChunkModeActiveRegister</pVariable>"
                       "<Formula>WIDTH * HEIGHT * ((PIXELFORMAT>>16)&amp;0xFF) / 8 + CHUNKS * 32</Formula>");
    std::string add =
        "<Enumeration Name=\"LineSelector\" NameSpace=\"Standard\">"
        "<EnumEntry Name=\"Line1\" NameSpace=\"Standard\"><Value>1</Value></EnumEntry>"
        "<EnumEntry Name=\"Line2\" NameSpace=\"Standard\"><Value>2</Value></EnumEntry>"
        "<pValue>LineSelectorInteger</pValue></Enumeration>\n"
        "<Integer Name=\"LineSelectorInteger\" NameSpace=\"Custom\"><Value>1</Value></Integer>\n"
        "<Enumeration Name=\"LineMode\" NameSpace=\"Standard\">"
        "<EnumEntry Name=\"Input\" NameSpace=\"Standard\"><Value>0</Value></EnumEntry>"
        "<EnumEntry Name=\"Output\" NameSpace=\"Standard\"><Value>1</Value></EnumEntry>"
        "<pValue>LineModeRegister</pValue></Enumeration>\n"
        "<IntReg Name=\"LineModeRegister\" NameSpace=\"Custom\"><Address>0x9200</Address><pIndex Offset=\"0x4\">LineSelectorInteger</pIndex>"
        "<Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort><Sign>Unsigned</Sign><Endianess>BigEndian</Endianess></IntReg>\n"
        "<Enumeration Name=\"LineSource\" NameSpace=\"Standard\">"
        "<EnumEntry Name=\"Off\" NameSpace=\"Standard\"><Value>0</Value></EnumEntry>"
        "<EnumEntry Name=\"ExposureActive\" NameSpace=\"Standard\"><Value>1</Value></EnumEntry>"
        "<pValue>LineSourceRegister</pValue></Enumeration>\n"
        "<IntReg Name=\"LineSourceRegister\" NameSpace=\"Custom\"><Address>0x9220</Address><pIndex Offset=\"0x4\">LineSelectorInteger</pIndex>"
        "<Length>4</Length><AccessMode>RW</AccessMode><pPort>Device</pPort><Sign>Unsigned</Sign><Endianess>BigEndian</Endianess></IntReg>\n"
        "<Boolean Name=\"ChunkModeActive\" NameSpace=\"Standard\"><pValue>ChunkModeActiveRegister</pValue><OnValue>1</OnValue><OffValue>0</OffValue></Boolean>\n" +
        reg("ChunkModeActiveRegister", kChunkModeActive) +
        "<Enumeration Name=\"ChunkSelector\" NameSpace=\"Standard\">"
        "<EnumEntry Name=\"LineStatusAll\" NameSpace=\"Standard\"><Value>0</Value></EnumEntry>"
        "<pValue>ChunkSelectorRegister</pValue></Enumeration>\n" +
        reg("ChunkSelectorRegister", kChunkSelector) +
        "<Boolean Name=\"ChunkEnable\" NameSpace=\"Standard\"><pValue>ChunkEnableRegister</pValue><OnValue>1</OnValue><OffValue>0</OffValue></Boolean>\n" +
        reg("ChunkEnableRegister", kChunkEnable) +
        "<Integer Name=\"ChunkLineStatusAll\" NameSpace=\"Standard\"><pValue>ChunkLineStatusAllRegister</pValue></Integer>\n" +
        reg("ChunkLineStatusAllRegister", 0, "RO", "LineStatusChunkPort") +
        "<Port Name=\"LineStatusChunkPort\" NameSpace=\"Custom\"><ChunkID>5241</ChunkID></Port>\n";
    const size_t at = xml.find("<Port Name=\"Device\"");
    if (at == std::string::npos) {
        fprintf(stderr, "gev_vsync_camera: the fake camera's XML has no Device port\n");
        exit(1);
    }
    return xml.insert(at, add);
}

std::vector<std::string> frame_files(const std::string &dir)
{
    std::vector<std::string> names;
    DIR *d = opendir(dir.c_str());
    if (!d) return names;
    while (dirent *e = readdir(d))
        if (strstr(e->d_name, ".png")) names.push_back(dir + "/" + e->d_name);
    closedir(d);
    std::sort(names.begin(), names.end());
    return names;
}

guint32 read_reg(ArvFakeCamera *cam, guint32 a)
{
    guint32 v = 0;
    arv_fake_camera_read_register(cam, a, &v);
    return v;
}

void put16(std::vector<unsigned char> &p, unsigned v) { p.push_back(v >> 8), p.push_back(v & 0xff); }
void put32(std::vector<unsigned char> &p, guint32 v) { put16(p, v >> 16), put16(p, v & 0xffff); }

// One GVSP packet: status 0, block (frame) id, content type and packet id.
std::vector<unsigned char> header(guint16 block, unsigned content, guint32 packet_id)
{
    std::vector<unsigned char> p;
    put16(p, 0);
    put16(p, block);
    put32(p, (guint32(content) << 24) | (packet_id & 0xffffff));
    return p;
}

struct Stream {
    int sock = -1;
    sockaddr_in to{};
    guint16 block = 0;
};

const unsigned kImageExtendedChunk = 0x4001;

void send_frame(Stream &s, ArvFakeCamera *cam, const cv::Mat &img, guint64 ts_ns, guint32 line_status)
{
    if (++s.block == 0) s.block = 1;   // block id 0 is reserved
    const bool chunks = read_reg(cam, kChunkModeActive) && read_reg(cam, kChunkEnable);
    std::vector<unsigned char> payload(img.data, img.data + img.total());
    if (chunks) {   // the image chunk, then ChunkLineStatusAll; each followed by its id and length
        put32(payload, kChunkIdImage);
        put32(payload, guint32(img.total()));
        put32(payload, line_status);
        put32(payload, kChunkIdLineStatusAll);
        put32(payload, 4);
    }
    auto send = [&](const std::vector<unsigned char> &p) {
        sendto(s.sock, p.data(), p.size(), 0, reinterpret_cast<const sockaddr *>(&s.to), sizeof s.to);
    };
    guint32 id = 0;
    std::vector<unsigned char> p = header(s.block, 1, id++);
    put16(p, 0);
    put16(p, chunks ? kImageExtendedChunk : 0x0001);
    put32(p, guint32(ts_ns >> 32));
    put32(p, guint32(ts_ns & 0xffffffff));
    put32(p, ARV_PIXEL_FORMAT_MONO_8);
    put32(p, guint32(img.cols));
    put32(p, guint32(img.rows));
    put32(p, 0), put32(p, 0);
    put16(p, 0), put16(p, 0);
    send(p);
    guint32 size = read_reg(cam, kStreamPacketSize) & 0xffff;
    if (size < 576) size = 576;
    const size_t per = size - 20 - 8 - 8;   // IP, UDP, GVSP headers
    for (size_t off = 0; off < payload.size(); off += per) {
        p = header(s.block, 3, id++);
        p.insert(p.end(), payload.begin() + long(off), payload.begin() + long(std::min(payload.size(), off + per)));
        send(p);
    }
    p = header(s.block, 2, id);
    put16(p, 0);
    put16(p, chunks ? kImageExtendedChunk : 0x0001);
    put32(p, guint32(img.rows));
    send(p);
}

struct Camera {
    std::string address, id;
    ArvGvFakeCamera *gv = nullptr;
    ArvFakeCamera *cam = nullptr;
    std::vector<cv::Mat> frames;
    cv::Mat dark;
    Stream s;
    bool streaming = false;
    long first_gated = -1, sent = 0, gated = 0;
};

int usage()
{
    fprintf(stderr, "usage: gev_vsync_camera FEED_FD [--gate-line N] [--clock-rate R] ADDRESS=FRAMES_DIR...\n");
    return 2;
}

// One exposure at VSYNC edge `edge` (time t, gate level) for a camera, if it is acquiring.
void expose(Camera &c, long edge, double t, unsigned gate, int gate_line, double clock_rate)
{
    const bool on = arv_fake_camera_get_acquisition_status(c.cam) != 0 && arv_fake_camera_get_control_channel_privilege(c.cam) != 0;
    if (!on) {
        if (c.streaming)
            fprintf(stderr, "gev_vsync_camera: %s: acquisition stopped after %ld frames (%ld gated)\n", c.id.c_str(), c.sent, c.gated);
        c.streaming = false;
        return;
    }
    if (!c.streaming) {   // AcquisitionStart: the stream goes where the host asked, the scan's frames count anew
        GSocketAddress *a = arv_fake_camera_get_stream_address(c.cam);
        g_socket_address_to_native(a, &c.s.to, sizeof c.s.to, nullptr);
        g_object_unref(a);
        c.s.to.sin_port = htons(guint16(read_reg(c.cam, kStreamPort)));
        c.streaming = true;
        c.first_gated = -1;
        c.sent = c.gated = 0;
    }
    const cv::Mat *img = &c.dark;
    if (gate) {
        if (c.first_gated < 0) c.first_gated = edge;
        const long k = edge - c.first_gated;
        if (k < long(c.frames.size())) img = &c.frames[size_t(k)];
        c.gated++;
    }
    const guint64 ts = kClockOffsetNs + guint64(t * clock_rate * 1e9 + 0.5);
    // ExposureActive on the strobe line (1) during the exposure, the gate on its input line
    send_frame(c.s, c.cam, *img, ts, (1u << 1) | (gate ? 1u << gate_line : 0u));
    c.sent++;
}

}  // namespace

int main(int argc, char **argv)
{
    if (argc < 3) return usage();
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    signal(SIGTERM, on_term);
    signal(SIGINT, on_term);
    FILE *feed = fdopen(atoi(argv[1]), "r");
    int gate_line = 2;
    double clock_rate = 1.0;
    std::vector<Camera> cams;
    for (int i = 2; i < argc; i++) {
        const std::string a = argv[i];
        if (a == "--gate-line" && i + 1 < argc) gate_line = atoi(argv[++i]);
        else if (a == "--clock-rate" && i + 1 < argc) clock_rate = atof(argv[++i]);
        else if (a.find('=') != std::string::npos && a[0] != '-') {
            Camera c;
            c.address = a.substr(0, a.find('='));
            for (const std::string &f : frame_files(a.substr(a.find('=') + 1))) c.frames.push_back(cv::imread(f, cv::IMREAD_GRAYSCALE));
            if (c.frames.empty() || c.frames[0].empty()) {
                fprintf(stderr, "gev_vsync_camera: no PNG frames in %s\n", a.c_str());
                return 2;
            }
            c.dark = cv::Mat::zeros(c.frames[0].size(), CV_8UC1);
            cams.push_back(c);
        } else {
            return usage();
        }
    }
    if (!feed || cams.empty() || gate_line < 0 || gate_line > 31 || !(clock_rate > 0)) return usage();

    char dir[] = "/tmp/gev_vsync_camera.XXXXXX";
    if (!mkdtemp(dir)) return 1;
    const std::string xml_path = std::string(dir) + "/camera.xml";
    const std::string xml = camera_xml();
    FILE *xf = fopen(xml_path.c_str(), "w");
    if (!xf || fwrite(xml.data(), 1, xml.size(), xf) != xml.size()) return 1;
    fclose(xf);
    for (size_t i = 0; i < cams.size(); i++) {
        Camera &c = cams[i];
        const std::string serial = "RACSCAM" + std::to_string(i + 1);
        c.gv = arv_gv_fake_camera_new_full(c.address.c_str(), serial.c_str(), xml_path.c_str());
        if (!c.gv || !arv_gv_fake_camera_is_running(c.gv)) {
            fprintf(stderr, "gev_vsync_camera: cannot listen on %s (no such address, or GVCP port 3956 taken?)\n", c.address.c_str());
            return 1;
        }
        c.id = "Aravis-Fake-" + serial;
        c.cam = arv_gv_fake_camera_get_fake_camera(c.gv);
        arv_fake_camera_write_register(c.cam, kTriggerModeFrameStart, 1);     // the fake's own frame thread waits...
        arv_fake_camera_write_register(c.cam, kTriggerSourceFrameStart, 0);   // ...for a Line0 trigger that never comes
        arv_fake_camera_write_register(c.cam, kSpareTriggerMode, 0);
        // A camera drops the host's control (and stops streaming) when no
        // heartbeat came for this long; the fake camera's 3 s passed beside two
        // busy loops (the host's heartbeat thread or this process starved):
        // a simulated camera on a starved machine gets 60 s.
        arv_fake_camera_write_register(c.cam, kHeartbeatTimeout, 60000);
        arv_fake_camera_write_register(c.cam, ARV_FAKE_CAMERA_REGISTER_WIDTH, guint32(c.frames[0].cols));
        arv_fake_camera_write_register(c.cam, ARV_FAKE_CAMERA_REGISTER_HEIGHT, guint32(c.frames[0].rows));
        // the stream leaves from the camera's own address, as a real camera's:
        // Aravis' receiver filters the packets by their source
        c.s.sock = socket(AF_INET, SOCK_DGRAM, 0);
        sockaddr_in from{};
        from.sin_family = AF_INET;
        if (inet_pton(AF_INET, c.address.c_str(), &from.sin_addr) != 1 ||
            bind(c.s.sock, reinterpret_cast<const sockaddr *>(&from), sizeof from) != 0) {
            fprintf(stderr, "gev_vsync_camera: cannot send from %s\n", c.address.c_str());
            return 1;
        }
        printf("CAMERA %s %s\n", c.address.c_str(), c.id.c_str());
    }
    unlink(xml_path.c_str());
    rmdir(dir);
    fflush(stdout);

    char line[160];
    while (!g_stop && fgets(line, sizeof line, feed)) {
        long edge;
        double t;
        unsigned wa, wb, gate;
        if (sscanf(line, "V %ld %lf %u %u %u", &edge, &t, &wa, &wb, &gate) != 5) continue;
        for (Camera &c : cams) expose(c, edge, t, gate, gate_line, clock_rate);
    }
    for (Camera &c : cams) {
        close(c.s.sock);
        g_object_unref(c.gv);
    }
    return 0;
}
