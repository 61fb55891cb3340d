#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <regex>
#include <set>
#include <stdexcept>

#include "avpuppet/core/json_fields.h"
#include "avpuppet/experiment/experiment_page.h"

namespace avp::experiment {
namespace {

// The byte offset of the first malformed UTF-8 sequence, or npos.
std::size_t InvalidUtf8At(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xe  ? 2
                      : (c >> 3) == 0x1e ? 3
                                         : -1;
    if (extra < 0 || i + extra >= s.size()) return i;
    for (int k = 1; k <= extra; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return i;
    i += 1 + extra;
  }
  return std::string_view::npos;
}

std::set<std::string> Placeholders(const std::string& text) {
  static const std::regex kPlaceholder(R"(\{(\w+)\})");
  std::set<std::string> names;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kPlaceholder);
       it != std::sregex_iterator(); ++it)
    names.insert((*it)[1].str());
  return names;
}

}  // namespace

PageWords DefaultPageWords() {
  const nlohmann::json j = nlohmann::json::parse(DefaultPageWordsJson());
  return j.get<PageWords>();
}

PageWords MergePageWords(const PageWords& replacements) {
  PageWords words = DefaultPageWords();
  for (const auto& [key, text] : replacements) {
    const auto found = words.find(key);
    if (found == words.end()) {
      std::string known;
      for (const auto& entry : words) known += (known.empty() ? "" : ", ") + entry.first;
      throw std::runtime_error("no page word '" + key + "' (there are " + known + ")");
    }
    const std::set<std::string> allowed = Placeholders(found->second);
    for (const std::string& name : Placeholders(text))
      if (!allowed.count(name))
        throw std::runtime_error("page word '" + key + "' has no {" + name + "} to fill");
    found->second = text;
  }
  return words;
}

PageWords ReadPageWords(const std::filesystem::path& file) {
  const std::string text = json_fields::ReadText(file);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object())
    throw std::runtime_error(file.string() + ": page words are a JSON object of strings");
  PageWords words;
  for (const auto& [key, value] : j.items()) {
    if (!value.is_string())
      throw std::runtime_error(file.string() + ": page word '" + key + "' is not a string");
    words[key] = value.get<std::string>();
  }
  try {
    MergePageWords(words);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  return words;
}

std::string_view PageTextFormatName(PageText::Format format) {
  return format == PageText::Format::kHtml ? "html" : "markdown";
}

PageText ReadPageText(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  PageText text;
  if (ext == ".md" || ext == ".markdown")
    text.format = PageText::Format::kMarkdown;
  else if (ext == ".html" || ext == ".htm")
    text.format = PageText::Format::kHtml;
  else
    throw std::runtime_error(file.string() + ": the page's texts are Markdown (.md) or HTML " +
                             "(.html), not '" + ext + "'");
  text.text = json_fields::ReadText(file);
  if (text.text.rfind("\xEF\xBB\xBF", 0) == 0) text.text.erase(0, 3);  // a BOM
  if (const std::size_t at = InvalidUtf8At(text.text); at != std::string_view::npos)
    throw std::runtime_error(file.string() + ": not UTF-8 (byte " + std::to_string(at) +
                             "); save it as UTF-8");
  if (text.text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw std::runtime_error(file.string() + ": empty");
  return text;
}

}  // namespace avp::experiment
