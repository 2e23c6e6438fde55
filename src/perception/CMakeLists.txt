# OpenCV stays private: no perception header includes it, so skill and the planners that read an
# ObjectTrack never compile against it.
saki_add_module(perception
  SOURCES calibration.cc demonstration.cc recover.cc stereo.cc track.cc
  PUBLIC_DEPS saki::core
  PRIVATE_DEPS saki_opencv_core saki_opencv_imgproc saki_opencv_imgcodecs saki_opencv_calib3d)

saki_add_module_test(perception
  SOURCES test/track_test.cc test/stereo_test.cc test/set_down_test.cc test/hold_test.cc test/press_test.cc
    test/support_test.cc
  DEPS saki::perception saki_opencv_core saki_opencv_imgproc saki_opencv_imgcodecs)
