find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
# FindHDF5 probes with a C compile; the project itself is C++ only.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(axisbench_hdf5 INTERFACE)
target_include_directories(axisbench_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(axisbench_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
target_compile_definitions(axisbench_hdf5 INTERFACE ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
axisbench_layer(io
  SOURCES heatmap.cpp demo_file.cpp html.cpp video.cpp
  PUBLIC_DEPS axisbench_core
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio axisbench_hdf5)
