# The round trip speaker -> avatar -> our tracker, and the lip-reading test on it (eval-transfer).
avp_library(transfer SOURCES face_measures.cpp transfer_eval.cpp word_reading.cpp
            DEPS avpuppet::core avpuppet::articulatory avpuppet::io avpuppet::pipeline
                 avpuppet::puppet avpuppet::tracking
            PRIVATE_DEPS avpuppet::appearance avpuppet::eval avpuppet::video)
avp_test(transfer/transfer_eval_test SOURCES transfer_eval_test.cpp DEPS avpuppet::transfer)
avp_test(transfer/transfer_eval_data_test SOURCES transfer_eval_data_test.cpp
         DEPS avpuppet::transfer LABELS data COST 10)
