# The command functions as a library, so that they get unit tests; the binary is main.cpp on it.
avp_library(cli
            SOURCES tracking_flags.cpp interrupt.cpp serve_until_signal.cpp track_command.cpp
                    eval_commands.cpp bench_command.cpp articulatory_commands.cpp
                    puppet_commands.cpp annotate_command.cpp appearance_commands.cpp
                    landmark_model_commands.cpp stimuli_command.cpp experiment_command.cpp
                    analyze_command.cpp avatar_flags.cpp transfer_command.cpp model_flags.cpp
                    output_guard.cpp batch_command.cpp face_state_files.cpp live_command.cpp
            DEPS avpuppet::tracking avpuppet::articulatory avpuppet::pipeline avpuppet::puppet
                 avpuppet::eval avpuppet::io avpuppet::annotate avpuppet::appearance
                 avpuppet::personal avpuppet::stimuli avpuppet::experiment avpuppet::analysis
                 avpuppet::video avpuppet::transfer avpuppet::batch avpuppet::live CLI11::CLI11)

add_executable(avpuppet main.cpp)
target_link_libraries(avpuppet PRIVATE avpuppet::cli)
set_target_properties(avpuppet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

avp_test(cli/interrupt_test SOURCES interrupt_test.cpp DEPS avpuppet::cli)
avp_test(cli/output_guard_test SOURCES output_guard_test.cpp DEPS avpuppet::cli)
avp_test(cli/articulatory_commands_test SOURCES articulatory_commands_test.cpp
         DEPS avpuppet::cli avpuppet::pipeline_testing)

# End to end through the binary: the error paths need no data (unit, so the sanitizer build
# runs them too); the checks on real clips are four tests that CTest runs side by side.
avp_script_test(cli/cli_errors_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors_test.sh $<TARGET_FILE:avpuppet>
                COST 5)
# The README's flags and the commands' --help agree (readme_flags_test.py).
avp_script_test(cli/readme_flags_test
                COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_flags_test.py
                        $<TARGET_FILE:avpuppet> ${PROJECT_SOURCE_DIR}/README.md
                COST 15)
set(cost_track 19)
set(cost_appearance 6)
set(cost_tracker 8)
set(cost_arkit 5)
foreach(part track appearance tracker arkit)
  avp_script_test(cli/cli_${part}_data_test
                  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_${part}_data_test.sh
                          $<TARGET_FILE:avpuppet>
                  LABELS data COST ${cost_${part}})
endforeach()
# avpuppet live --realtime --vmc to oscdump (liblo-tools), --csv, Ctrl-C, nobody listening.
avp_script_test(cli/cli_live_data_test
                COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_live_data_test.py
                        $<TARGET_FILE:avpuppet>
                LABELS data COST 20)
