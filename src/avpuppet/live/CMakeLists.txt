# liblo (Debian's liblo-dev) sends the OSC bundles; only osc_sender.cpp sees its types. SDL2
# (libsdl2-dev) opens the window; only window.cpp sees it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
pkg_check_modules(AVP_SDL2 REQUIRED IMPORTED_TARGET sdl2)

avp_library(live
            SOURCES vmc_messages.cpp osc_sender.cpp realtime_source.cpp latest_frame_source.cpp
                    face_loss.cpp online_model.cpp window.cpp live_view.cpp live_job.cpp
                    live_bench.cpp
            DEPS avpuppet::core avpuppet::io avpuppet::video avpuppet::avatar
                 avpuppet::tracking avpuppet::articulatory avpuppet::puppet
            PRIVATE_DEPS avpuppet::pipeline avpuppet::render PkgConfig::LIBLO PkgConfig::AVP_SDL2
                         Threads::Threads)
avp_test(live/vmc_messages_test SOURCES vmc_messages_test.cpp DEPS avpuppet::live)
avp_test(live/osc_sender_test SOURCES osc_sender_test.cpp DEPS avpuppet::live)
avp_test(live/realtime_source_test SOURCES realtime_source_test.cpp DEPS avpuppet::live)
avp_test(live/latest_frame_source_test SOURCES latest_frame_source_test.cpp DEPS avpuppet::live)
avp_test(live/face_loss_test SOURCES face_loss_test.cpp DEPS avpuppet::live)

# Sends known face states over VMC for vmc_oscdump_test: not a test itself.
add_executable(vmc_send_frames vmc_send_frames.cpp)
target_link_libraries(vmc_send_frames PRIVATE avpuppet::live)
# A real receiver (oscdump, from liblo-tools) checks what arrives: names, types, values, counts.
avp_script_test(live/vmc_oscdump_test
                COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/vmc_oscdump_test.py
                        $<TARGET_FILE:vmc_send_frames>
                COST 5)

# The window in a virtual X server, screenshots tracked by our tracker, --record, Ctrl-C, no
# display, a face that leaves the picture: on a GRID clip, through the binary.
avp_script_test(live/live_window_data_test
                COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/live_window_data_test.py
                        $<TARGET_FILE:avpuppet>
                LABELS data COST 20 TIMEOUT 300)
