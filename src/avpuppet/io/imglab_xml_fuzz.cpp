// libFuzzer harness: dlib imglab XML (training and evaluation sets).
#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/io/imglab_xml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "faces.xml");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::io::ReadImglabXml(path); });
  return 0;
}
