// camera.h - frame sources through OpenCV, each tagged NGA or SGA:
//   "v4l2:/dev/video0" (or "v4l2:0")  a V4L2 camera (cv::CAP_V4L2)
//   "file:scan.avi"                   a video file
//   "folder:DIR"                      the images of a folder, sorted by name
//   "aravis:DEVICE[?options]"         a GenICam (GigE Vision, USB3 Vision) camera (camera_aravis.h)
// Frames come out 8-bit grey (colour converted with cv::COLOR_BGR2GRAY, or one
// channel when `channel` >= 0, e.g. 2 = red for a red laser).
#pragma once
#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace racs {

enum class CameraTag { nga, sga };
const char *camera_tag_name(CameraTag t);

struct Frame {
    cv::Mat gray;           // CV_8UC1
    double t_s = 0;         // timestamp: the source's own (video position, device) or index / fps
    long index = 0;
    CameraTag tag = CameraTag::nga;
    int gate = -1;          // the controller's camera gate at this frame's start: 1 high, 0 low, -1 not known
};

class FrameSource {
public:
    virtual ~FrameSource() = default;
    // false at the end of a file or folder, or when the device delivers nothing.
    virtual bool grab(Frame &f) = 0;
    virtual std::string describe() const = 0;
};

// One camera image (1, 3 or 4 channels, 8 or 16 bits) as 8-bit grey: one
// channel when 0 <= channel < channels, else the luminance.
cv::Mat camera_gray(const cv::Mat &in, int channel);

// Throws std::runtime_error naming the spec when it cannot be opened.
// frame_rate: a folder's frames per second, a GenICam camera's AcquisitionFrameRate.
std::unique_ptr<FrameSource> open_camera(const std::string &spec, CameraTag tag, int channel = -1,
                                         double frame_rate = 30.0);

}  // namespace racs
