find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

axisbench_layer(cue
  SOURCES axis_cue.cpp cue.cpp cue_spec.cpp cue_type.cpp draw.cpp perturb.cpp plucker.cpp png.cpp
    reticle.cpp trace.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs)
