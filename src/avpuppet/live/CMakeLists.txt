# liblo (Debian's liblo-dev) sends the OSC bundles; only osc_sender.cpp sees its types.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)

avp_library(live SOURCES vmc_messages.cpp osc_sender.cpp realtime_source.cpp live_job.cpp
            DEPS avpuppet::core avpuppet::io avpuppet::video avpuppet::avatar
                 avpuppet::tracking
            PRIVATE_DEPS avpuppet::pipeline PkgConfig::LIBLO)
avp_test(live/vmc_messages_test SOURCES vmc_messages_test.cpp DEPS avpuppet::live)
avp_test(live/osc_sender_test SOURCES osc_sender_test.cpp DEPS avpuppet::live)
avp_test(live/realtime_source_test SOURCES realtime_source_test.cpp DEPS avpuppet::live)

# Sends known face states over VMC for vmc_oscdump_test: not a test itself.
add_executable(vmc_send_frames vmc_send_frames.cpp)
target_link_libraries(vmc_send_frames PRIVATE avpuppet::live)
# A real receiver (oscdump, from liblo-tools) checks what arrives: names, types, values, counts.
avp_script_test(live/vmc_oscdump_test
                COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/vmc_oscdump_test.py
                        $<TARGET_FILE:vmc_send_frames>
                COST 5)
