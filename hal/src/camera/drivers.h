// The built-in drivers' registry entries (internal to hal/).
#pragma once

#include <camploc/hal/camera.h>

namespace camploc::hal::detail {

DriverEntry v4l2DriverEntry();
DriverEntry recordingDriverEntry();
DriverEntry patternDriverEntry();
#ifdef CAMPLOC_HAVE_LIBCAMERA
DriverEntry libcameraDriverEntry();
#endif

}  // namespace camploc::hal::detail
