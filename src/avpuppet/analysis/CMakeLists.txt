find_package(Boost 1.74 REQUIRED)  # Boost.Math (header-only): the F and chi-square distributions

avp_library(analysis
            SOURCES answers.cpp scores.cpp rm_anova.cpp analysis.cpp report.cpp
            DEPS avpuppet::core Eigen3::Eigen
            PRIVATE_DEPS avpuppet::io Boost::headers)

avp_test(analysis/answers_test SOURCES answers_test.cpp DEPS avpuppet::analysis)
avp_test(analysis/scores_test SOURCES scores_test.cpp DEPS avpuppet::analysis)
avp_test(analysis/rm_anova_test SOURCES rm_anova_test.cpp DEPS avpuppet::analysis)
avp_test(analysis/report_test SOURCES report_test.cpp DEPS avpuppet::analysis)

# End to end through the binary (defined in cli/): malformed input, and the ANOVA against
# statsmodels' AnovaRM. Debian's python3 (/usr/bin) is preferred: it is where apt installs
# python3-statsmodels, whatever python3 comes first in PATH.
find_program(AVP_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(AVP_SYSTEM_PYTHON3 python3)
avp_script_test(analysis/analyze_cli_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/analyze_cli_test.sh $<TARGET_FILE:avpuppet>
                COST 8)
avp_script_test(analysis/anova_reference_test
                COMMAND ${AVP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/anova_reference_test.py
                        $<TARGET_FILE:avpuppet>)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(analysis/answers_csv_fuzz SOURCES answers_csv_fuzz.cpp DEPS avpuppet::analysis)
