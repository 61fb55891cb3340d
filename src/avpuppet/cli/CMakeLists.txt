# The command functions as a library, so that they get unit tests; the binary is main.cpp on it.
avp_library(cli
            SOURCES tracking_flags.cpp interrupt.cpp serve_until_signal.cpp track_command.cpp
                    eval_commands.cpp bench_command.cpp articulatory_commands.cpp
                    puppet_commands.cpp annotate_command.cpp appearance_commands.cpp
                    landmark_model_commands.cpp stimuli_command.cpp experiment_command.cpp
                    analyze_command.cpp
            DEPS avpuppet::tracking avpuppet::articulatory avpuppet::pipeline avpuppet::puppet
                 avpuppet::eval avpuppet::io avpuppet::annotate avpuppet::appearance
                 avpuppet::personal avpuppet::stimuli avpuppet::experiment avpuppet::analysis
                 avpuppet::video CLI11::CLI11)

add_executable(avpuppet main.cpp)
target_link_libraries(avpuppet PRIVATE avpuppet::cli)
set_target_properties(avpuppet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

avp_test(cli/interrupt_test SOURCES interrupt_test.cpp DEPS avpuppet::cli)
avp_test(cli/articulatory_commands_test SOURCES articulatory_commands_test.cpp
         DEPS avpuppet::cli avpuppet::pipeline_testing)

add_test(NAME cli/cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:avpuppet>)
set_tests_properties(cli/cli_test PROPERTIES LABELS "data" ENVIRONMENT "AVP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
