#include "vision/camera.h"

#include "vision/camera_aravis.h"
#include "vision/intrinsics.h"   // list_images

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cctype>
#include <chrono>
#include <stdexcept>
#include <vector>

namespace racs {

const char *camera_tag_name(CameraTag t) { return t == CameraTag::nga ? "NGA" : "SGA"; }

cv::Mat camera_gray(const cv::Mat &in, int channel)
{
    cv::Mat g;
    if (in.channels() == 1) g = in;
    else if (channel >= 0 && channel < in.channels()) cv::extractChannel(in, g, channel);
    else cv::cvtColor(in, g, in.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    if (g.depth() != CV_8U) g.convertTo(g, CV_8U, g.depth() == CV_16U ? 1.0 / 256 : 1.0);
    return g;
}

namespace {
class CaptureSource : public FrameSource {
public:
    CaptureSource(const std::string &spec, bool device, const std::string &target, CameraTag tag, int ch)
        : spec_(spec), device_(device), tag_(tag), ch_(ch)
    {
        bool ok;
        if (device) {
            char *end = nullptr;
            long idx = strtol(target.c_str(), &end, 10);
            ok = (*end == 0) ? cap_.open(int(idx), cv::CAP_V4L2) : cap_.open(target, cv::CAP_V4L2);
        } else {
            ok = cap_.open(target);
        }
        if (!ok || !cap_.isOpened()) throw std::runtime_error("cannot open camera '" + spec + "'");
    }
    bool grab(Frame &f) override
    {
        cv::Mat m;
        if (!cap_.read(m) || m.empty()) return false;
        f.gray = camera_gray(m, ch_);
        f.index = n_++;
        f.tag = tag_;
        if (device_) {
            f.t_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        } else {
            f.t_s = cap_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
        }
        return true;
    }
    std::string describe() const override { return std::string(camera_tag_name(tag_)) + " " + spec_; }

private:
    std::string spec_;
    bool device_;
    CameraTag tag_;
    int ch_;
    cv::VideoCapture cap_;
    long n_ = 0;
};

class FolderSource : public FrameSource {
public:
    FolderSource(const std::string &spec, const std::string &dir, CameraTag tag, int ch, double fps)
        : spec_(spec), tag_(tag), ch_(ch), fps_(fps)
    {
        files_ = list_images(dir);
        if (files_.empty()) throw std::runtime_error("camera '" + spec + "': no images in the folder");
        // Files numbered by the camera (frame_000123.png) keep their number, so a
        // missing file is a dropped frame; otherwise the position counts.
        for (const std::string &f : files_) {
            const size_t dot = f.find_last_of('.');
            size_t e = dot == std::string::npos ? f.size() : dot, b = e;
            while (b > 0 && isdigit((unsigned char)f[b - 1])) b--;
            if (b == e || e - b > 9) { numbers_.clear(); break; }
            const long v = std::stol(f.substr(b, e - b));
            if (!numbers_.empty() && v <= numbers_.back()) { numbers_.clear(); break; }   // not a frame sequence
            numbers_.push_back(v);
        }
    }
    bool grab(Frame &f) override
    {
        while (next_ < files_.size()) {
            cv::Mat m = cv::imread(files_[next_], cv::IMREAD_UNCHANGED);
            const long i = numbers_.empty() ? long(next_) : numbers_[next_];
            next_++;
            if (m.empty()) continue;   // unreadable file: skipped, like a dropped frame
            f.gray = camera_gray(m, ch_);
            f.index = i;
            f.t_s = i / fps_;
            f.tag = tag_;
            return true;
        }
        return false;
    }
    std::string describe() const override { return std::string(camera_tag_name(tag_)) + " " + spec_; }

private:
    std::string spec_;
    CameraTag tag_;
    int ch_;
    double fps_;
    std::vector<std::string> files_;
    std::vector<long> numbers_;   // frame number of each file (empty: by position)
    size_t next_ = 0;
};
}  // namespace

std::unique_ptr<FrameSource> open_camera(const std::string &spec, CameraTag tag, int channel, double frame_rate)
{
    const size_t colon = spec.find(':');
    if (colon == std::string::npos || colon + 1 == spec.size())
        throw std::runtime_error("camera '" + spec + "' must be v4l2:DEVICE, file:PATH, folder:DIR or aravis:DEVICE");
    const std::string kind = spec.substr(0, colon), target = spec.substr(colon + 1);
    if (kind == "v4l2") return std::make_unique<CaptureSource>(spec, true, target, tag, channel);
    if (kind == "file") return std::make_unique<CaptureSource>(spec, false, target, tag, channel);
    if (kind == "folder") {
        if (!(frame_rate > 0)) throw std::runtime_error("a folder camera's frame rate must be positive");
        return std::make_unique<FolderSource>(spec, target, tag, channel, frame_rate);
    }
    if (kind == "aravis") return open_aravis_camera(spec, target, tag, channel, frame_rate);
    throw std::runtime_error("camera '" + spec + "': unknown kind '" + kind + "' (v4l2, file, folder, aravis)");
}

}  // namespace racs
