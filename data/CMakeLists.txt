find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs photo)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)

egom2p_add_library(NAME data
  SRCS
    clip_streams.cpp
    depth_codec.cpp
    libav_util.cpp
    text_table.cpp
    video_reader.cpp
    video_writer.cpp
  LINK egom2p_framework opencv_core opencv_imgproc
  PRIVATE_LINK PkgConfig::LIBAV opencv_imgcodecs opencv_photo yaml-cpp)
