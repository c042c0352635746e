#include "vision/camera_aravis.h"

#include "base/log.h"

#include <arv.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <vector>

namespace racs {

namespace {

// The pixel formats racs converts, and the OpenCV type of one image row of each.
struct PixelFormat {
    const char *name;
    ArvPixelFormat arv;
    int cv_type;
    bool rgb;   // channel order R, G, B (OpenCV's is B, G, R)
};
const PixelFormat kFormats[] = {
    {"Mono8", ARV_PIXEL_FORMAT_MONO_8, CV_8UC1, false},
    {"Mono16", ARV_PIXEL_FORMAT_MONO_16, CV_16UC1, false},
    {"RGB8", ARV_PIXEL_FORMAT_RGB_8_PACKED, CV_8UC3, true},
    {"BGR8", ARV_PIXEL_FORMAT_BGR_8_PACKED, CV_8UC3, false},
};

std::string take_error(GError **e)
{
    std::string m = *e && (*e)->message ? (*e)->message : "unknown Aravis error";
    g_clear_error(e);
    return m;
}

// "ID?a=1&b=2" -> ID and the options; unknown options are refused.
std::string split_options(const std::string &spec, const std::string &target, std::map<std::string, std::string> *opts)
{
    const size_t q = target.find('?');
    const std::string id = target.substr(0, q);
    if (id.empty()) throw std::runtime_error("camera '" + spec + "': aravis: needs a device id or address (aravis:DEVICE)");
    if (q == std::string::npos) return id;
    size_t p = q + 1;
    while (p <= target.size()) {
        size_t amp = target.find('&', p);
        if (amp == std::string::npos) amp = target.size();
        const std::string kv = target.substr(p, amp - p), key = kv.substr(0, kv.find('='));
        if (kv.find('=') == std::string::npos ||
            (key != "pixel" && key != "strobe" && key != "strobe_source" && key != "gate" && key != "timeout_ms" && key != "buffers"))
            throw std::runtime_error("camera '" + spec + "': unknown option '" + kv +
                                     "' (pixel=, strobe=, strobe_source=, gate=, timeout_ms=, buffers=)");
        (*opts)[key] = kv.substr(key.size() + 1);
        p = amp + 1;
    }
    return id;
}

std::string join(const char **v, guint n)
{
    std::string s;
    for (guint i = 0; i < n; i++) s += (i ? ", " : "") + std::string(v[i]);
    return s.empty() ? "none" : s;
}

// gate=LineN -> N; gate=none -> -1.
int gate_line_bit(const std::string &spec, const std::string &gate)
{
    if (gate == "none") return -1;
    char *end = nullptr;
    const long n = gate.compare(0, 4, "Line") == 0 ? strtol(gate.c_str() + 4, &end, 10) : -1;
    if (!end || *end || end == gate.c_str() + 4 || n < 0 || n > 63)
        throw std::runtime_error("camera '" + spec + "': gate= names the camera's input line wired to the controller's "
                                 "camera gate (Line0 .. Line63) or is none, not '" + gate + "'");
    return int(n);
}

class AravisSource : public FrameSource {
public:
    AravisSource(const std::string &spec, const std::string &target, CameraTag tag, int channel, double rate)
        : spec_(spec), tag_(tag), ch_(channel)
    {
        std::map<std::string, std::string> o{{"pixel", "Mono8"}, {"strobe", "Line1"}, {"strobe_source", "ExposureActive"},
                                             {"gate", "none"}, {"timeout_ms", "2000"}, {"buffers", "auto"}};
        const std::string id = split_options(spec, target, &o);
        char *end = nullptr;
        const long t = strtol(o["timeout_ms"].c_str(), &end, 10);
        if (*end || t <= 0 || t > 600000) throw std::runtime_error("camera '" + spec + "': timeout_ms must be 1 .. 600000");
        timeout_us_ = guint64(t) * 1000;
        if (o["buffers"] != "auto") {
            buffers_ = strtol(o["buffers"].c_str(), &end, 10);
            if (*end || buffers_ < 2 || buffers_ > 10000) throw std::runtime_error("camera '" + spec + "': buffers must be 2 .. 10000 or auto");
        }
        rate_ = rate;
        for (const PixelFormat &f : kFormats)
            if (o["pixel"] == f.name) fmt_ = &f;
        if (!fmt_)
            throw std::runtime_error("camera '" + spec + "': racs reads the pixel formats Mono8, Mono16, RGB8, BGR8, not '" +
                                     o["pixel"] + "'");
        gate_bit_ = gate_line_bit(spec, o["gate"]);

        GError *e = nullptr;
        cam_ = arv_camera_new(id.c_str(), &e);
        if (!cam_) {
            const std::string why = take_error(&e);
            arv_update_device_list();
            std::string found;
            for (unsigned i = 0; i < arv_get_n_devices(); i++)
                found += (i ? ", " : "") + std::string(arv_get_device_id(i)) + " (" + arv_get_device_address(i) + ")";
            throw std::runtime_error("cannot open GenICam camera '" + spec + "': " + why +
                                     "; cameras found: " + (found.empty() ? "none" : found));
        }
        try {
            configure(o, rate);
            start();
            // With the gate, the camera runs before the scan and its gate-low
            // frames are skipped: open returns once it delivers, so a camera
            // that sends nothing (or no gate) is refused before the laser goes on.
            if (gate_bit_ >= 0 && !(have_pending_ = next(pending_)))
                throw std::runtime_error("camera '" + spec_ + "' (" + model_ + ") delivered no frame within timeout_ms after "
                                         "its acquisition started");
        } catch (...) {
            release();
            throw;
        }
    }
    ~AravisSource() override { release(); }

    bool grab(Frame &f) override
    {
        if (have_pending_) {
            f = pending_;
            have_pending_ = false;
            return true;
        }
        return next(f);
    }
    std::string describe() const override { return std::string(camera_tag_name(tag_)) + " " + spec_ + " (" + model_ + ")"; }

private:
    bool next(Frame &f)
    {
        for (;;) {
            ArvBuffer *b = arv_stream_timeout_pop_buffer(stream_, timeout_us_);
            if (!b) return false;   // nothing within timeout_ms: the camera stopped delivering
            bool ok;
            try {
                ok = convert(b, f);
            } catch (...) {
                arv_stream_push_buffer(stream_, b);
                throw;
            }
            arv_stream_push_buffer(stream_, b);
            if (ok) return true;
            incomplete_++;   // a frame lost on the wire: skipped, like a dropped frame
        }
    }

    void configure(std::map<std::string, std::string> &o, double rate)
    {
        GError *e = nullptr;
        ArvDevice *dev = arv_camera_get_device(cam_);
        const char *vendor = arv_camera_get_vendor_name(cam_, nullptr), *model = arv_camera_get_model_name(cam_, nullptr);
        model_ = std::string(vendor ? vendor : "?") + " " + (model ? model : "?");

        guint n = 0;
        const char **avail = arv_camera_dup_available_pixel_formats_as_strings(cam_, &n, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot list its pixel formats: " + take_error(&e));
        bool offered = false;
        for (guint i = 0; i < n; i++) offered = offered || o["pixel"] == avail[i];
        const std::string list = join(avail, n);
        g_free(avail);
        if (!offered)
            throw std::runtime_error("camera '" + spec_ + "' (" + model_ + ") offers no pixel format '" + o["pixel"] +
                                     "' (it offers: " + list + ")");
        arv_camera_set_pixel_format_from_string(cam_, o["pixel"].c_str(), &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot set PixelFormat " + o["pixel"] + ": " + take_error(&e));

        // Free-running at the scan's rate, every exposure strobing the controller's VSYNC.
        arv_camera_clear_triggers(cam_, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot switch its triggers off: " + take_error(&e));
        arv_camera_set_acquisition_mode(cam_, ARV_ACQUISITION_MODE_CONTINUOUS, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot set continuous acquisition: " + take_error(&e));
        if (rate > 0) {
            arv_camera_set_frame_rate(cam_, rate, &e);
            if (e) throw std::runtime_error("camera '" + spec_ + "': cannot set AcquisitionFrameRate: " + take_error(&e));
            const double got = arv_camera_get_frame_rate(cam_, &e);
            if (e || std::fabs(got - rate) > 0.01 * rate) {
                char m[160];
                snprintf(m, sizeof m, "runs at %.3f Hz, not the scan's %.3f Hz (its limit at this exposure and region?)", got, rate);
                g_clear_error(&e);
                throw std::runtime_error("camera '" + spec_ + "' " + m);
            }
        }
        if (o["strobe"] != "none") {
            if (!arv_device_is_feature_available(dev, "LineSelector", nullptr) ||
                !arv_device_is_feature_available(dev, "LineSource", nullptr))
                throw std::runtime_error("camera '" + spec_ + "' (" + model_ + ") has no LineSelector/LineSource: racs cannot route "
                                         "its exposure strobe to the controller's VSYNC; set the strobe in the camera's user "
                                         "set and open it with strobe=none");
            set_enum(dev, "LineSelector", o["strobe"]);
            if (arv_device_is_feature_available(dev, "LineMode", nullptr)) set_enum(dev, "LineMode", "Output");
            set_enum(dev, "LineSource", o["strobe_source"]);
        }
        if (gate_bit_ >= 0) enable_gate_chunk(dev, o["gate"]);
        if (ARV_IS_GV_DEVICE(dev)) {   // the largest packet the path carries: fewer packets per frame
            arv_camera_gv_auto_packet_size(cam_, &e);
            g_clear_error(&e);
        }
        gint x, y, w, h;
        arv_camera_get_region(cam_, &x, &y, &w, &h, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot read its region: " + take_error(&e));
        model_ += ", " + std::to_string(w) + "x" + std::to_string(h) + " " + fmt_->name;
    }

    // The camera gate from the camera itself: its input line `gate` (wired to
    // the controller's CAMERA_GATE output) sampled at each exposure's start, in
    // the frame's chunk data (SFNC ChunkLineStatusAll, one bit per line).
    void enable_gate_chunk(ArvDevice *dev, const std::string &gate)
    {
        GError *e = nullptr;
        const bool chunks = arv_camera_are_chunks_available(cam_, &e);
        g_clear_error(&e);
        if (!chunks || !arv_device_is_feature_available(dev, "ChunkLineStatusAll", nullptr))
            throw std::runtime_error("camera '" + spec_ + "' (" + model_ + ") cannot report the controller's camera gate on " +
                                     gate + ": it has no " + (chunks ? "ChunkLineStatusAll chunk" : "chunk data (ChunkModeActive)") +
                                     "; open it with gate=none (see docs/racsd.md: a camera without the gate)");
        arv_camera_set_chunks(cam_, "LineStatusAll", &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot enable the LineStatusAll chunk: " + take_error(&e));
        parser_ = arv_camera_create_chunk_parser(cam_);
        if (!parser_) throw std::runtime_error("camera '" + spec_ + "': cannot parse its chunk data");
    }

    void set_enum(ArvDevice *dev, const char *feature, const std::string &value)
    {
        GError *e = nullptr;
        guint n = 0;
        const char **v = arv_device_dup_available_enumeration_feature_values_as_strings(dev, feature, &n, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot read " + feature + ": " + take_error(&e));
        bool known = false;
        for (guint i = 0; i < n; i++) known = known || value == v[i];
        const std::string list = join(v, n);
        g_free(v);
        if (!known)
            throw std::runtime_error("camera '" + spec_ + "': " + feature + " has no value '" + value + "' (it has: " + list + ")");
        arv_device_set_string_feature_value(dev, feature, value.c_str(), &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot set " + feature + " = " + value + ": " + take_error(&e));
    }

    void start()
    {
        GError *e = nullptr;
        stream_ = arv_camera_create_stream(cam_, nullptr, nullptr, &e);
        if (!stream_) throw std::runtime_error("camera '" + spec_ + "': cannot open its stream: " + take_error(&e));
        const guint payload = arv_camera_get_payload(cam_, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot read its payload size: " + take_error(&e));
        // The frames wait in these buffers until grab() takes them: a camera
        // that runs ahead of the scan's processing loses the frames it finds no
        // buffer for. auto: two seconds of frames (an SGA program is 1-2 s),
        // within 256 MiB, at least 16.
        long n = buffers_;
        if (n <= 0) {
            n = std::lround(std::ceil(2 * std::max(rate_, 8.0)));
            n = std::max(16L, std::min(n, long((256u << 20) / std::max(payload, 1u))));
        }
        for (long i = 0; i < n; i++) arv_stream_push_buffer(stream_, arv_buffer_new(payload, nullptr));
        arv_camera_start_acquisition(cam_, &e);
        if (e) throw std::runtime_error("camera '" + spec_ + "': cannot start acquisition: " + take_error(&e));
        acquiring_ = true;
    }

    bool convert(ArvBuffer *b, Frame &f)
    {
        const ArvBufferPayloadType type = arv_buffer_get_payload_type(b);
        if (arv_buffer_get_status(b) != ARV_BUFFER_STATUS_SUCCESS ||
            (type != ARV_BUFFER_PAYLOAD_TYPE_IMAGE && type != ARV_BUFFER_PAYLOAD_TYPE_EXTENDED_CHUNK_DATA))
            return false;
        if (arv_buffer_get_image_pixel_format(b) != fmt_->arv)
            throw std::runtime_error("camera '" + spec_ + "' sent a frame in pixel format 0x" +
                                     std::to_string(unsigned(arv_buffer_get_image_pixel_format(b))) + ", not " + fmt_->name);
        const int w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
        size_t size = 0;
        const void *data = arv_buffer_get_image_data(b, &size);
        const size_t row = size_t(w) * CV_ELEM_SIZE(fmt_->cv_type);
        if (!data || w <= 0 || h <= 0 || size < row * size_t(h)) return false;
        cv::Mat m(h, w, fmt_->cv_type, const_cast<void *>(data), row);
        if (fmt_->rgb) cv::cvtColor(m, m, cv::COLOR_RGB2BGR);
        f.gray = camera_gray(m, ch_).clone();   // the buffer goes back to the stream
        // The camera's own clock (GVSP leader timestamp, ns); a camera without
        // one gets the host's arrival time, which carries the network's jitter.
        const guint64 ts = arv_buffer_get_timestamp(b);
        f.t_s = double(ts ? ts : arv_buffer_get_system_timestamp(b)) * 1e-9;
        // GigE Vision 1.x block ids are 16 bits: unwrap them into a frame count.
        const guint64 id = arv_buffer_get_frame_id(b);
        if (have_id_) index_ += long(guint16(id - last_id_));
        else index_ = 0, have_id_ = true;
        last_id_ = id;
        f.index = index_;
        f.tag = tag_;
        f.gate = -1;
        if (parser_) {
            GError *e = nullptr;
            const gint64 lines = arv_buffer_has_chunks(b) ? arv_chunk_parser_get_integer_value(parser_, b, "ChunkLineStatusAll", &e) : -1;
            if (e || lines < 0)
                throw std::runtime_error("camera '" + spec_ + "' sent frame " + std::to_string(id) +
                                         " without its ChunkLineStatusAll (the camera gate)" + (e ? ": " + take_error(&e) : ""));
            f.gate = int((lines >> gate_bit_) & 1);
        }
        return true;
    }

    void release()
    {
        if (acquiring_) arv_camera_stop_acquisition(cam_, nullptr);
        acquiring_ = false;
        if (stream_) {
            guint64 done = 0, failed = 0, underruns = 0;
            arv_stream_get_statistics(stream_, &done, &failed, &underruns);
            if (failed || underruns || incomplete_)
                RLOG_WARN("camera %s: %llu frames, %llu failed, %llu lost for want of a buffer", spec_.c_str(),
                          (unsigned long long)done, (unsigned long long)failed, (unsigned long long)underruns);
            g_object_unref(stream_);
        }
        stream_ = nullptr;
        if (parser_) g_object_unref(parser_);
        parser_ = nullptr;
        if (cam_) g_object_unref(cam_);
        cam_ = nullptr;
    }

    std::string spec_, model_;
    CameraTag tag_;
    int ch_;
    const PixelFormat *fmt_ = nullptr;
    guint64 timeout_us_ = 2000000;
    long buffers_ = 0;    // 0: auto
    double rate_ = 0;
    ArvCamera *cam_ = nullptr;
    ArvStream *stream_ = nullptr;
    ArvChunkParser *parser_ = nullptr;
    int gate_bit_ = -1;   // the camera gate's bit in ChunkLineStatusAll; -1 without the gate
    Frame pending_;       // the first frame, taken while opening (with the gate)
    bool have_pending_ = false;
    bool acquiring_ = false;
    bool have_id_ = false;
    guint64 last_id_ = 0;
    long index_ = 0, incomplete_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_aravis_camera(const std::string &spec, const std::string &target, CameraTag tag,
                                                int channel, double frame_rate)
{
    return std::make_unique<AravisSource>(spec, target, tag, channel, frame_rate);
}

}  // namespace racs
