# avpuppet batch: a corpus manifest through the pipeline's steps, resumable (a SQLite state
# database), in worker processes of the binary itself; --shard for a Slurm job array.
avp_library(batch SOURCES manifest.cpp plan.cpp state_db.cpp batch_job.cpp
            DEPS avpuppet::core avpuppet::io avpuppet::sql avpuppet::video)

avp_test(batch/batch_test SOURCES batch_test.cpp DEPS avpuppet::batch)
# The binary's batch command on GRID clips: resuming, a failing item, Ctrl-C and kill -9.
avp_script_test(batch/batch_data_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_data_test.sh
                        $<TARGET_FILE:avpuppet>
                LABELS data COST 20)
# The job-array script on a real single-node Slurm cluster that the test starts (root only).
avp_script_test(batch/batch_slurm_test
                COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_slurm_test.sh
                        $<TARGET_FILE:avpuppet>
                LABELS data COST 45 TIMEOUT 600)
# Both run avatar jobs that take both cores: alone, so that they do not starve a browser test's
# playback beside them (ctest -j2 counts PROCESSORS).
foreach(test batch/batch_data_test batch/batch_slurm_test)
  if(TEST ${test})
    set_tests_properties(${test} PROPERTIES PROCESSORS 2)
  endif()
endforeach()
