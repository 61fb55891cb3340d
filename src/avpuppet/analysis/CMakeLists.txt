find_package(Boost 1.74 REQUIRED)  # Boost.Math (header-only): the F and chi-square distributions

# glmm.R is compiled in as a string (as the pages of annotate and experiment), so the binary
# needs nothing beside it; FitGlmm writes it to a scratch folder and runs Rscript on it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/glmm.R)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/glmm.R AVP_GLMM_SCRIPT)
configure_file(glmm_script.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/glmm_script.cpp @ONLY)

avp_library(analysis
            SOURCES answers.cpp scores.cpp rm_anova.cpp psychometric.cpp glmm.cpp analysis.cpp
                    report.cpp ${CMAKE_CURRENT_BINARY_DIR}/glmm_script.cpp
            DEPS avpuppet::core Eigen3::Eigen
            PRIVATE_DEPS avpuppet::io avpuppet::video Boost::headers)

avp_test(analysis/answers_test SOURCES answers_test.cpp DEPS avpuppet::analysis)
avp_test(analysis/scores_test SOURCES scores_test.cpp DEPS avpuppet::analysis)
avp_test(analysis/rm_anova_test SOURCES rm_anova_test.cpp DEPS avpuppet::analysis)
avp_test(analysis/report_test SOURCES report_test.cpp DEPS avpuppet::analysis)

# A simulated experiment with known thresholds and slope (testing/simulated_answers.h).
avp_library(analysis_testing SOURCES testing/simulated_answers.cpp
            DEPS avpuppet::core PRIVATE_DEPS avpuppet::experiment)
# Also against R's glm (Rscript, from scripts/setup's r-cran-lme4).
avp_test(analysis/psychometric_test SOURCES psychometric_test.cpp
         DEPS avpuppet::analysis avpuppet::analysis_testing avpuppet::video)
# Our glmm.R path against lme4 called directly in R on the same answers.csv.
avp_test(analysis/glmm_test SOURCES glmm_test.cpp
         DEPS avpuppet::analysis avpuppet::analysis_testing avpuppet::video COST 30)

# End to end through the binary (defined in cli/): malformed input, and the ANOVA against
# statsmodels' AnovaRM. Debian's python3 (/usr/bin) is preferred: it is where apt installs
# python3-statsmodels, whatever python3 comes first in PATH.
find_program(AVP_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(AVP_SYSTEM_PYTHON3 python3)
avp_script_test(analysis/analyze_cli_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/analyze_cli_test.sh $<TARGET_FILE:avpuppet>
                COST 60)
avp_script_test(analysis/anova_reference_test
                COMMAND ${AVP_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/anova_reference_test.py
                        $<TARGET_FILE:avpuppet>)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(analysis/answers_csv_fuzz SOURCES answers_csv_fuzz.cpp DEPS avpuppet::analysis)
