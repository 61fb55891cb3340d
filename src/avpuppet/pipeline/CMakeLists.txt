avp_library(pipeline SOURCES params_pipeline.cpp
            DEPS avpuppet::core avpuppet::video avpuppet::tracking avpuppet::appearance
                 avpuppet::articulatory avpuppet::io)
avp_library(pipeline_testing SOURCES testing/synthetic_inputs.cpp
            DEPS avpuppet::pipeline avpuppet::articulatory_testing avpuppet::io)

avp_test(pipeline/params_pipeline_test SOURCES params_pipeline_test.cpp
         DEPS avpuppet::pipeline_testing)
