#include "avpuppet/experiment/placeholder_manifest.h"

#include <fstream>
#include <stdexcept>
#include <string>

namespace avp::experiment {

std::filesystem::path WritePlaceholderManifest(const std::filesystem::path& dir,
                                               const PlaceholderDesign& design) {
  std::filesystem::create_directories(dir / "videos");
  const std::filesystem::path path = dir / "manifest.csv";
  std::ofstream csv(path);
  csv << "file,item,consonant,vowel,modality,snr_db,speaker\n";
  for (const std::string& v : design.vowels)
    for (const std::string& c : design.consonants)
      for (const std::string& item : design.items)
        for (const std::string& snr : design.snrs)
          for (const std::string& m : design.modalities) {
            const std::string id = v + c + v + "_" + item;
            const std::string file =
                "videos/" + id + "_" + m + "_" + (snr.empty() ? "clear" : snr) + ".mp4";
            std::string bytes = "placeholder video " + file;
            if (bytes.size() < design.file_bytes) bytes.resize(design.file_bytes, '.');
            std::ofstream(dir / file, std::ios::binary) << bytes;
            csv << file << "," << id << "," << c << "," << v << "," << m << "," << snr << ",s1\n";
          }
  if (!csv) throw std::runtime_error(path.string() + ": cannot write");
  return path;
}

}  // namespace avp::experiment
