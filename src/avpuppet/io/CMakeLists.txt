avp_library(io SOURCES pts.cpp imglab_xml.cpp landmark_csv.cpp table_sidecar.cpp csv_reader.cpp
                    grid_align.cpp deeplabcut_csv.cpp text_util.cpp arkit_files.cpp
            DEPS avpuppet::core PRIVATE_DEPS dlib::dlib)

# Synthetic-input tests are "unit" so the asan preset (label unit only) exercises the parsers
# and writers; the real-data checks live in separate *_data_test executables.
avp_test(io/pts_test SOURCES pts_test.cpp DEPS avpuppet::io)
avp_test(io/pts_data_test SOURCES pts_data_test.cpp DEPS avpuppet::io LABELS data)
avp_test(io/imglab_xml_test SOURCES imglab_xml_test.cpp DEPS avpuppet::io)
avp_test(io/imglab_xml_data_test SOURCES imglab_xml_data_test.cpp DEPS avpuppet::io LABELS data)
avp_test(io/landmark_csv_test SOURCES landmark_csv_test.cpp DEPS avpuppet::io)
avp_test(io/grid_align_test SOURCES grid_align_test.cpp DEPS avpuppet::io)
avp_test(io/arkit_files_test SOURCES arkit_files_test.cpp DEPS avpuppet::io
         nlohmann_json::nlohmann_json)
# libFuzzer harnesses (the fuzz preset; seeds in testdata/fuzz/)
avp_fuzzer(io/landmark_csv_fuzz SOURCES landmark_csv_fuzz.cpp DEPS avpuppet::io)
avp_fuzzer(io/track_sidecar_fuzz SOURCES track_sidecar_fuzz.cpp DEPS avpuppet::io)
avp_fuzzer(io/pts_fuzz SOURCES pts_fuzz.cpp DEPS avpuppet::io)
avp_fuzzer(io/imglab_xml_fuzz SOURCES imglab_xml_fuzz.cpp DEPS avpuppet::io)
avp_fuzzer(io/deeplabcut_csv_fuzz SOURCES deeplabcut_csv_fuzz.cpp DEPS avpuppet::io)
avp_fuzzer(io/grid_align_fuzz SOURCES grid_align_fuzz.cpp DEPS avpuppet::io)
