// The experiment's page: an HTML document served at GET / by ExperimentServer, running on
// jsPsych, whose files it loads from the same server (/assets/NAME): nothing is fetched from
// elsewhere. Its source is experiment_page.html beside this header; the build compiles it in
// with the npm packages' files from node_modules (page_assets.cmake).
//
// The researcher's own texts (consent, instructions) reach the page as PageText, its own words
// (buttons, titles, messages) as PageWords.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace avp::experiment {

std::string_view ExperimentPage();

// A file the page loads, as served at /assets/NAME.
struct PageAsset {
  std::string_view name;          // e.g. jspsych.js
  std::string_view content_type;  // e.g. text/javascript; charset=utf-8
  std::string_view content;
};
const std::vector<PageAsset>& PageAssets();

// A text the researcher wrote for the page, in any language: HTML, shown as it is, or
// Markdown, which the page renders (marked, bundled). Trusted as the page itself is.
struct PageText {
  enum class Format { kHtml, kMarkdown };
  Format format = Format::kMarkdown;
  std::string text;  // UTF-8
};
// Reads FILE.md / FILE.markdown (Markdown) or FILE.html / FILE.htm (HTML). Throws
// std::runtime_error naming the file if it cannot be read, is not UTF-8 or has another
// extension.
PageText ReadPageText(const std::filesystem::path& file);
std::string_view PageTextFormatName(PageText::Format format);  // "html", "markdown"

// The page's own words (buttons, titles, messages: HTML with {name} placeholders), by key:
// experiment_page_words.json beside this header, in English. A study in another language
// replaces any of them (`experiment serve --page-words FILE.json`).
using PageWords = std::map<std::string, std::string>;
std::string_view DefaultPageWordsJson();
PageWords DefaultPageWords();
// Reads replacements for some of the words: a JSON object of strings, every key one of
// DefaultPageWords()'s, using no placeholder the default lacks. Throws std::runtime_error
// naming the file and the key otherwise.
PageWords ReadPageWords(const std::filesystem::path& file);
// `replacements` over the defaults; throws std::runtime_error for a key or placeholder the
// defaults lack.
PageWords MergePageWords(const PageWords& replacements);

}  // namespace avp::experiment
