avp_library(stimuli
            SOURCES segmentation.cpp noise.cpp stimulus_list.cpp stimuli_job.cpp
            DEPS avpuppet::core avpuppet::io avpuppet::video avpuppet::tracking
                 avpuppet::articulatory avpuppet::puppet
            PRIVATE_DEPS avpuppet::pipeline nlohmann_json::nlohmann_json)

avp_test(stimuli/segmentation_test SOURCES segmentation_test.cpp DEPS avpuppet::stimuli)
avp_test(stimuli/noise_test SOURCES noise_test.cpp DEPS avpuppet::stimuli)
avp_test(stimuli/stimulus_list_test SOURCES stimulus_list_test.cpp DEPS avpuppet::stimuli)
avp_test(stimuli/grid_segmentation_data_test SOURCES grid_segmentation_data_test.cpp
         DEPS avpuppet::stimuli LABELS data)
avp_test(stimuli/stimuli_job_data_test SOURCES stimuli_job_data_test.cpp DEPS avpuppet::stimuli
         LABELS data COST 34)
avp_test(stimuli/stimuli_job_test SOURCES stimuli_job_test.cpp DEPS avpuppet::stimuli)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(stimuli/stimulus_list_fuzz SOURCES stimulus_list_fuzz.cpp DEPS avpuppet::stimuli)
