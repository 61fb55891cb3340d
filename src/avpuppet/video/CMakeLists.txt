# OpenCV is a public dependency: opencv_interop.h includes OpenCV headers and other stages'
# .cpp files include it. The imported OpenCV targets bring their include directories as
# system includes, which keeps OpenCV's own C++20 deprecation warnings out of -Werror builds.
# Only core and imgproc: video and images are decoded with FFmpeg's libraries, libpng and
# libjpeg directly (opencv_videoio and opencv_imgcodecs pull ~210 shared libraries, which cost
# every command ~0.3 s of dynamic linking before main()). libavdevice (cameras) is opened with
# dlopen when a camera is: only its header is needed here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVP_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libswresample
                  libavutil)
pkg_check_modules(AVP_LIBAVDEVICE REQUIRED libavdevice)
pkg_check_modules(AVP_IMAGE_CODECS REQUIRED IMPORTED_TARGET libpng libjpeg)
avp_library(video
            SOURCES image_io.cpp opencv_interop.cpp resample.cpp video_source.cpp libav_decoder.cpp
                    video_writer.cpp child_process.cpp ffprobe.cpp ffmpeg_encoder.cpp audio_io.cpp
            DEPS avpuppet::core opencv_core opencv_imgproc
            PRIVATE_DEPS PkgConfig::AVP_LIBAV PkgConfig::AVP_IMAGE_CODECS Threads::Threads ${CMAKE_DL_LIBS})
target_include_directories(avpuppet_video PRIVATE ${AVP_LIBAVDEVICE_INCLUDE_DIRS})

avp_test(video/image_io_test SOURCES image_io_test.cpp DEPS avpuppet::video)
avp_test(video/resample_test SOURCES resample_test.cpp DEPS avpuppet::video)
avp_test(video/prefetching_source_test SOURCES prefetching_source_test.cpp DEPS avpuppet::video)
avp_test(video/image_folder_test SOURCES image_folder_test.cpp DEPS avpuppet::video)
avp_test(video/camera_test SOURCES camera_test.cpp DEPS avpuppet::video)
avp_test(video/video_writer_test SOURCES video_writer_test.cpp DEPS avpuppet::video)
avp_test(video/ffmpeg_encoder_test SOURCES ffmpeg_encoder_test.cpp DEPS avpuppet::video)
avp_test(video/audio_io_test SOURCES audio_io_test.cpp DEPS avpuppet::video)
avp_test(video/video_source_test SOURCES video_source_test.cpp DEPS avpuppet::video
         LABELS data)
