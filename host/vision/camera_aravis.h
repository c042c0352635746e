// camera_aravis.h - GenICam cameras (GigE Vision, USB3 Vision) through Aravis 0.8,
// the camera spec "aravis:DEVICE[?option=value&...]" of open_camera (camera.h).
//
// DEVICE is what Aravis calls the device id ("Basler-21234567",
// "Aravis-Fake-GV01") or the camera's IP address; options:
//   pixel=Mono8         the camera's PixelFormat (Mono8, Mono16, RGB8, BGR8)
//   strobe=Line1        the output line wired to the scanner controller's VSYNC
//                       input; "none" leaves the camera's lines as they are
//                       (a camera whose strobe is set in its saved user set)
//   strobe_source=ExposureActive   what drives that line (SFNC LineSource)
//   gate=Line2          the input line wired to the controller's CAMERA_GATE
//                       output: each frame's Frame.gate is that line's level at
//                       the exposure, from the frame's chunk data (SFNC
//                       ChunkLineStatusAll); a camera without that chunk is
//                       refused. "none" (the default): Frame.gate is -1, a
//                       camera without the gate (docs/racsd.md)
//   timeout_ms=2000     how long grab() waits for a frame before it reports none
//   buffers=auto        frames held for grab(): auto is two seconds of frames
//                       at the frame rate (at least 16, within 256 MiB); a camera
//                       that runs ahead of the processing loses what finds none
// The camera free-runs at the scan's frame rate (AcquisitionFrameRate) and its
// strobe is the firmware's VSYNC: the controller numbers and timestamps every
// exposure, and FramePairer checks the camera's own timestamps (the GVSP
// leader's, in the camera's clock) against the controller's. With the gate,
// the pairer knows which of the camera's frames is the scan's first.
#pragma once
#include "vision/camera.h"

#include <memory>
#include <string>

namespace racs {

// Throws std::runtime_error naming the spec and the cause (no such device, a
// pixel format the camera does not offer, a strobe line it does not have).
std::unique_ptr<FrameSource> open_aravis_camera(const std::string &spec, const std::string &target, CameraTag tag,
                                                int channel, double frame_rate);

}  // namespace racs
