#include "avpuppet/analysis/report.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>

#include "avpuppet/core/atomic_file.h"

namespace avp::analysis {
namespace {

namespace fs = std::filesystem;

// Locale-free numbers: `digits` significant digits (enough for the 1e-6 checks in the tests).
std::string Num(double v, int digits = 10) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}
std::string Num(const std::optional<double>& v, int digits = 10) {
  return v ? Num(*v, digits) : "";
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  return std::string(buf, r.ptr);
}
std::string Percent(double proportion, int decimals = 2) {
  return Fixed(100 * proportion, decimals);
}

std::string PValue(const std::optional<double>& p) {
  if (!p) return "-";
  if (*p < 0.001) return "< .001";
  std::string s = Fixed(*p, 3);
  return s.substr(s.find('.'));  // APA style: ".020"
}

// RFC 4180 quoting where needed (notes contain commas).
std::string CsvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<Snr> SnrLevels(const Analysis& a) {
  std::set<Snr> snrs;
  for (const CellScore& c : a.cells) snrs.insert(c.snr);
  return {snrs.begin(), snrs.end()};
}

std::vector<Modality> ModalitiesPresent(const Analysis& a) {
  std::set<int> m;
  for (const CellScore& c : a.cells) m.insert(static_cast<int>(c.modality));
  std::vector<Modality> out;
  for (int i : m) out.push_back(static_cast<Modality>(i));
  return out;
}

std::string SummaryCsv(const std::vector<ScoreSummary>& rows, unsigned by) {
  std::string out;
  if (by & kByModality) out += "modality,";
  if (by & kByVowel) out += "vowel,";
  if (by & kBySnr) out += "snr_db,";
  out += "participants,trials,mean,sd\n";
  for (const ScoreSummary& s : rows) {
    if (by & kByModality) out += std::string(ModalityName(*s.modality)) + ",";
    if (by & kByVowel) out += CsvCell(*s.vowel) + ",";
    if (by & kBySnr) out += SnrCell(*s.snr) + ",";
    out += std::to_string(s.participants) + "," + std::to_string(s.trials) + "," + Num(s.mean) +
           "," + Num(s.sd) + "\n";
  }
  return out;
}

std::string ParticipantsCsv(const Analysis& a) {
  std::string out = "group,participant,modality,vowel,snr_db,trials,correct,timeouts,score\n";
  for (const CellScore& c : a.cells)
    out += CsvCell(c.group) + "," + CsvCell(c.participant) + "," +
           std::string(ModalityName(c.modality)) + "," + CsvCell(c.vowel) + "," + SnrCell(c.snr) +
           "," + std::to_string(c.trials) + "," + std::to_string(c.correct) + "," +
           std::to_string(c.timeouts) + "," + Num(c.score()) + "\n";
  return out;
}

std::string ConfusionCsv(const Analysis& a) {
  std::string out = "modality,vowel,presented";
  for (const std::string& c : a.answers.consonants) out += "," + CsvCell(c);
  out += ",timeouts,trials,score\n";
  for (const ConfusionMatrix& m : a.confusions)
    for (std::size_t i = 0; i < m.consonants.size(); ++i) {
      if (m.trials[i] == 0) continue;
      out += std::string(ModalityName(m.modality)) + "," + CsvCell(m.vowel) + "," +
             CsvCell(m.consonants[i]);
      for (int count : m.counts[i]) out += "," + std::to_string(count);
      out += "," + std::to_string(m.timeouts[i]) + "," + std::to_string(m.trials[i]) + "," +
             Num(m.Score(i)) + "\n";
    }
  return out;
}

std::string VisualContributionCsv(const Analysis& a) {
  std::string out = "snr_db,c_n,c_s,c_a,c_rv,note\n";
  for (const VisualContribution& v : a.visual_contribution)
    out += SnrCell(v.snr) + "," + Num(v.c_n) + "," + Num(v.c_s) + "," + Num(v.c_a) + "," +
           Num(v.c_rv) + "," + CsvCell(v.note) + "\n";
  return out;
}

std::string AnovaCsv(const Analysis& a) {
  std::string out =
      "group,effect,ss,ss_error,df_num,df_den,F,p,partial_eta2,gg_epsilon,gg_df_num,gg_df_den,"
      "gg_p,mauchly_w,mauchly_chi2,mauchly_df,mauchly_p,note\n";
  for (const GroupAnova& g : a.anovas) {
    if (!g.ran) {
      out += CsvCell(g.group) + std::string(17, ',') + CsvCell(g.refusal) + "\n";
      continue;
    }
    for (const AnovaEffect& e : g.effects) {
      out += CsvCell(g.group) + "," + e.name + "," + Num(e.ss) + "," + Num(e.ss_error) + "," +
             Num(e.df_num) + "," + Num(e.df_den) + "," + Num(e.f) + "," + Num(e.p) + "," +
             Num(e.partial_eta2) + "," + Num(e.gg_epsilon) + "," + Num(e.gg_epsilon * e.df_num) +
             "," + Num(e.gg_epsilon * e.df_den) + "," + Num(e.gg_p) + ",";
      if (e.mauchly)
        out += Num(e.mauchly->w) + "," + Num(e.mauchly->chi2) + "," + Num(e.mauchly->df) + "," +
               Num(e.mauchly->p) + ",";
      else
        out += ",,,,";
      std::string note = e.mauchly_note;
      if (!e.f) note += std::string(note.empty() ? "" : "; ") + "no error variance: F undefined";
      out += CsvCell(note) + "\n";
    }
  }
  return out;
}

// --- SVG ---------------------------------------------------------------------------------

struct Style {
  const char* colour;
  const char* marker;  // circle, square, triangle, diamond
  bool filled;
};
Style ModalityStyle(Modality m) {
  switch (m) {
    case Modality::kHAO:
      return {"#1f5fa8", "circle", false};
    case Modality::kHAV:
      return {"#1f5fa8", "square", true};
    case Modality::kAAO:
      return {"#c8551b", "triangle", false};
    case Modality::kAAV:
      return {"#c8551b", "diamond", true};
  }
  return {"#000", "circle", true};
}

std::string Marker(const Style& s, double x, double y) {
  const std::string fill = s.filled ? s.colour : "white";
  const std::string attrs =
      " fill=\"" + fill + "\" stroke=\"" + s.colour + "\" stroke-width=\"1.6\"/>";
  const std::string m = s.marker;
  if (m == "circle")
    return "<circle cx=\"" + Fixed(x, 1) + "\" cy=\"" + Fixed(y, 1) + "\" r=\"4.5\"" + attrs;
  if (m == "square")
    return "<rect x=\"" + Fixed(x - 4, 1) + "\" y=\"" + Fixed(y - 4, 1) +
           "\" width=\"8\" height=\"8\"" + attrs;
  const auto poly = [&](std::initializer_list<std::pair<double, double>> pts) {
    std::string p;
    for (const auto& [dx, dy] : pts) p += Fixed(x + dx, 1) + "," + Fixed(y + dy, 1) + " ";
    return "<polygon points=\"" + p + "\"" + attrs;
  };
  if (m == "triangle") return poly({{0, -5.5}, {5, 4}, {-5, 4}});
  return poly({{0, -5.5}, {5, 0}, {0, 5.5}, {-5, 0}});
}

std::string Text(double x, double y, const std::string& s, const std::string& extra = "") {
  return "<text x=\"" + Fixed(x, 1) + "\" y=\"" + Fixed(y, 1) + "\"" +
         (extra.empty() ? "" : " " + extra) + ">" + XmlEscape(s) + "</text>\n";
}

std::string Line(double x1, double y1, double x2, double y2, const std::string& style) {
  return "<line x1=\"" + Fixed(x1, 1) + "\" y1=\"" + Fixed(y1, 1) + "\" x2=\"" + Fixed(x2, 1) +
         "\" y2=\"" + Fixed(y2, 1) + "\" " + style + "/>\n";
}

std::string SvgOpen(int width, int height) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) +
         "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) +
         " " + std::to_string(height) +
         "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"13\">\n"
         "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

}  // namespace

std::string ScoreBySnrSvg(const Analysis& a) {
  const std::vector<Snr> snrs = SnrLevels(a);
  const std::vector<Modality> modalities = ModalitiesPresent(a);
  constexpr int kWidth = 680, kHeight = 420;
  constexpr double kLeft = 64, kRight = 500, kTop = 40, kBottom = 360;
  const auto x_of = [&](std::size_t i) {
    return snrs.size() == 1 ? (kLeft + kRight) / 2
                            : kLeft + 30 + (kRight - kLeft - 60) * double(i) / (snrs.size() - 1);
  };
  const auto y_of = [&](double proportion) { return kBottom - (kBottom - kTop) * proportion; };
  std::string svg = SvgOpen(kWidth, kHeight);
  svg += Text((kLeft + kRight) / 2, 22, "Identification score by noise level",
              "text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\"");
  // Grid, y ticks, axes.
  for (int t = 0; t <= 100; t += 20) {
    const double y = y_of(t / 100.0);
    if (t > 0) svg += Line(kLeft, y, kRight, y, "stroke=\"#e3e3e3\" stroke-width=\"1\"");
    svg += Line(kLeft - 5, y, kLeft, y, "stroke=\"#333\" stroke-width=\"1\"");
    svg += Text(kLeft - 9, y + 4.5, std::to_string(t), "text-anchor=\"end\"");
  }
  for (std::size_t i = 0; i < snrs.size(); ++i) {
    svg += Line(x_of(i), kBottom, x_of(i), kBottom + 5, "stroke=\"#333\" stroke-width=\"1\"");
    svg += Text(x_of(i), kBottom + 20, SnrLabel(snrs[i]), "text-anchor=\"middle\"");
  }
  svg += Line(kLeft, kTop, kLeft, kBottom, "stroke=\"#333\" stroke-width=\"1.2\"");
  svg += Line(kLeft, kBottom, kRight, kBottom, "stroke=\"#333\" stroke-width=\"1.2\"");
  svg +=
      Text((kLeft + kRight) / 2, kBottom + 45, "Signal-to-noise ratio", "text-anchor=\"middle\"");
  svg += Text(
      18, (kTop + kBottom) / 2, "Identification score (%)",
      "text-anchor=\"middle\" transform=\"rotate(-90 18 " + Fixed((kTop + kBottom) / 2, 1) + ")\"");
  // Chance.
  const double yc = y_of(a.chance);
  svg +=
      Line(kLeft, yc, kRight, yc, "stroke=\"#777\" stroke-width=\"1.3\" stroke-dasharray=\"6 4\"");
  // Modalities: mean +- 1 SD over participants.
  std::map<std::pair<int, Snr>, const ScoreSummary*> at;
  for (const ScoreSummary& s : a.by_modality_snr) at[{static_cast<int>(*s.modality), *s.snr}] = &s;
  for (std::size_t k = 0; k < modalities.size(); ++k) {
    const Modality m = modalities[k];
    const Style st = ModalityStyle(m);
    // Side by side by a few pixels, so the error bars do not hide each other.
    const double shift = (double(k) - (double(modalities.size()) - 1) / 2) * 5;
    std::string path;
    std::string markers;
    for (std::size_t i = 0; i < snrs.size(); ++i) {
      const auto it = at.find({static_cast<int>(m), snrs[i]});
      if (it == at.end()) continue;
      const ScoreSummary& s = *it->second;
      const double x = x_of(i) + shift, y = y_of(s.mean);
      path += (path.empty() ? "M" : " L") + Fixed(x, 1) + "," + Fixed(y, 1);
      if (s.sd) {
        const double y0 = y_of(std::max(0.0, s.mean - *s.sd)),
                     y1 = y_of(std::min(1.0, s.mean + *s.sd));
        const std::string stroke = "stroke=\"" + std::string(st.colour) + "\" stroke-width=\"1\"";
        markers += Line(x, y0, x, y1, stroke) + Line(x - 4, y0, x + 4, y0, stroke) +
                   Line(x - 4, y1, x + 4, y1, stroke);
      }
      markers += Marker(st, x, y) + "\n";
    }
    svg += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + st.colour +
           "\" stroke-width=\"2\"/>\n";
    svg += markers;
  }
  // Legend.
  double ly = kTop + 10;
  for (Modality m : modalities) {
    const Style st = ModalityStyle(m);
    svg += Line(kRight + 20, ly, kRight + 48, ly,
                "stroke=\"" + std::string(st.colour) + "\" stroke-width=\"2\"");
    svg += Marker(st, kRight + 34, ly) + "\n";
    svg += Text(kRight + 56, ly + 4.5, std::string(ModalityName(m)));
    ly += 24;
  }
  svg += Line(kRight + 20, ly, kRight + 48, ly,
              "stroke=\"#777\" stroke-width=\"1.3\" stroke-dasharray=\"6 4\"");
  svg += Text(kRight + 56, ly + 4.5, "chance (" + Fixed(100 * a.chance, 0) + "%)");
  ly += 24;
  svg += Text(kRight + 20, ly + 4, "bars: +-1 SD", "fill=\"#555\" font-size=\"11\"");
  svg += Text(kRight + 20, ly + 18, "over participants", "fill=\"#555\" font-size=\"11\"");
  return svg + "</svg>\n";
}

std::string ConfusionSvg(const Analysis& a, Modality modality) {
  std::vector<const ConfusionMatrix*> panels;
  for (const ConfusionMatrix& m : a.confusions)
    if (m.modality == modality) panels.push_back(&m);
  const std::size_t k = a.answers.consonants.size();
  constexpr double kCell = 38, kGap = 70, kLeft = 60, kTop = 92;
  const double panel_width = kCell * (double(k) + 1.6);
  const int width = int(kLeft + panels.size() * (panel_width + kGap));
  const int height = int(kTop + kCell * double(k) + 60);
  std::string svg = SvgOpen(width, height);
  svg += Text(kLeft, 24,
              std::string(ModalityName(modality)) +
                  ": confusion matrices (counts; shade = share of the presented consonant)",
              "font-size=\"15\" font-weight=\"bold\"");
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const ConfusionMatrix& m = *panels[p];
    const double x0 = kLeft + double(p) * (panel_width + kGap);
    svg += Text(x0 + kCell * double(k) / 2, 50, "/" + m.vowel + "/",
                "text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\"");
    svg += Text(x0 + kCell * double(k) / 2, 68, "response", "text-anchor=\"middle\" fill=\"#555\"");
    svg += Text(x0 - 30, kTop + kCell * double(k) / 2, "presented",
                "text-anchor=\"middle\" fill=\"#555\" transform=\"rotate(-90 " + Fixed(x0 - 30, 1) +
                    " " + Fixed(kTop + kCell * double(k) / 2, 1) + ")\"");
    svg += Text(x0 + kCell * (double(k) + 0.8), kTop - 8, "score",
                "text-anchor=\"middle\" fill=\"#555\" font-size=\"11\"");
    for (std::size_t j = 0; j < k; ++j)
      svg +=
          Text(x0 + kCell * (double(j) + 0.5), kTop - 8, m.consonants[j], "text-anchor=\"middle\"");
    for (std::size_t i = 0; i < k; ++i) {
      const double y = kTop + kCell * double(i);
      svg += Text(x0 - 8, y + kCell / 2 + 4.5, m.consonants[i], "text-anchor=\"end\"");
      for (std::size_t j = 0; j < k; ++j) {
        const double share = m.trials[i] > 0 ? double(m.counts[i][j]) / m.trials[i] : 0.0;
        const auto channel = [&](int from, int to) {
          return std::to_string(int(std::lround(from + (to - from) * share)));
        };
        const std::string fill =
            "rgb(" + channel(255, 8) + "," + channel(255, 48) + "," + channel(255, 107) + ")";
        const double x = x0 + kCell * double(j);
        svg += "<rect x=\"" + Fixed(x, 1) + "\" y=\"" + Fixed(y, 1) + "\" width=\"" +
               Fixed(kCell, 1) + "\" height=\"" + Fixed(kCell, 1) + "\" fill=\"" + fill +
               "\" stroke=\"#ccc\" stroke-width=\"0.5\"/>\n";
        svg += Text(x + kCell / 2, y + kCell / 2 + 4.5, std::to_string(m.counts[i][j]),
                    "text-anchor=\"middle\" font-size=\"12\" fill=\"" +
                        std::string(share > 0.5 ? "white" : "#222") + "\"");
      }
      svg += Text(x0 + kCell * (double(k) + 0.8), y + kCell / 2 + 4.5,
                  m.trials[i] > 0 ? Fixed(100 * m.Score(i), 1) + "%" : "-",
                  "text-anchor=\"middle\" font-size=\"12\"");
    }
    svg += "<rect x=\"" + Fixed(x0, 1) + "\" y=\"" + Fixed(kTop, 1) + "\" width=\"" +
           Fixed(kCell * double(k), 1) + "\" height=\"" + Fixed(kCell * double(k), 1) +
           "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  }
  return svg + "</svg>\n";
}

namespace {

std::string MeanSd(const ScoreSummary& s) {
  return Percent(s.mean) + " (" + (s.sd ? Percent(*s.sd) : std::string("-")) + ")";
}

// The input, the response alternatives and the groups.
std::string MarkdownInput(const Analysis& a) {
  const AnswerSet& in = a.answers;
  std::map<std::string, std::set<std::string>> groups;
  for (const CellScore& c : a.cells) groups[c.group].insert(c.participant);
  std::string md = "# Identification experiment: analysis\n\n";
  md += "Input: `" + in.path.string() + "`: " + std::to_string(in.answers.size()) +
        " test trials analysed; " + std::to_string(in.practice_rows) + " practice rows ignored; " +
        std::to_string(in.timeouts) +
        " time-outs (empty response), counted as wrong in every score and left out of the "
        "confusion matrices.\n\n";
  std::string alternatives;
  for (const std::string& c : in.consonants) alternatives += (alternatives.empty() ? "" : ", ") + c;
  md += "Response alternatives: " + alternatives + " (chance " + Percent(a.chance, 1) + "%).\n\n";
  md += "| group | participants |\n|---|---|\n";
  for (const auto& [g, p] : groups) md += "| " + g + " | " + std::to_string(p.size()) + " |\n";
  return md;
}

// Each group's design and whether it is balanced.
std::string MarkdownDesign(const Analysis& a) {
  std::string md = "\n## Design\n\n";
  for (const GroupAnova& g : a.anovas) {
    md += "- **" + g.group + "**: " + std::to_string(g.participants.size()) + " participants, " +
          std::to_string(g.modalities.size()) + " modalities x " + std::to_string(g.vowels.size()) +
          " vowels x " + std::to_string(g.snrs.size()) + " noise levels, " +
          (g.min_trials == g.max_trials ? std::to_string(g.min_trials) + " trials per cell"
                                        : std::to_string(g.min_trials) + " to " +
                                              std::to_string(g.max_trials) + " trials per cell") +
          (g.design_problems.empty() ? ": balanced.\n" : ": **unbalanced**.\n");
    for (const std::string& p : g.design_problems) md += "  - " + p + "\n";
    for (const std::string& n : g.notes) md += "  - " + n + "\n";
  }
  return md;
}

// The identification scores by modality, vowel and noise.
std::string MarkdownScores(const Analysis& a) {
  std::string md =
      "\n## Identification scores\n\nPercent correct; mean (SD) over participants, each "
      "participant's trials pooled over the factors not shown.\n\n";
  md += "| modality | participants | score |\n|---|---|---|\n";
  for (const ScoreSummary& s : a.by_modality)
    md += "| " + std::string(ModalityName(*s.modality)) + " | " + std::to_string(s.participants) +
          " | " + MeanSd(s) + " |\n";
  const std::vector<Snr> snrs = SnrLevels(a);
  const auto wide = [&](const std::vector<ScoreSummary>& rows, bool with_vowel) {
    std::string t = with_vowel ? "| modality | vowel |" : "| modality |";
    for (const Snr& s : snrs) t += " " + SnrLabel(s) + " |";
    t += "\n|---|" + std::string(with_vowel ? "---|" : "");
    for (std::size_t i = 0; i < snrs.size(); ++i) t += "---|";
    t += "\n";
    std::map<std::pair<int, std::string>, std::map<Snr, const ScoreSummary*>> table;
    for (const ScoreSummary& s : rows)
      table[{static_cast<int>(*s.modality), s.vowel.value_or("")}][*s.snr] = &s;
    for (const auto& [key, by_snr] : table) {
      t += "| " + std::string(ModalityName(static_cast<Modality>(key.first))) + " |" +
           (with_vowel ? " /" + key.second + "/ |" : "");
      for (const Snr& s : snrs) {
        const auto it = by_snr.find(s);
        t += " " + (it == by_snr.end() ? std::string("-") : MeanSd(*it->second)) + " |";
      }
      t += "\n";
    }
    return t;
  };
  md += "\nBy modality and noise:\n\n" + wide(a.by_modality_snr, false);
  md += "\nBy modality and vowel:\n\n| modality | vowel | score |\n|---|---|---|\n";
  for (const ScoreSummary& s : a.by_modality_vowel)
    md += "| " + std::string(ModalityName(*s.modality)) + " | /" + *s.vowel + "/ | " + MeanSd(s) +
          " |\n";
  md += "\nBy modality, vowel and noise:\n\n" + wide(a.by_modality_vowel_snr, true);
  md += "\nEvery participant's score in every cell: `scores_participants.csv`.\n";
  md += "\n![Identification score against SNR](scores_by_snr.svg)\n";
  return md;
}

// The confusion matrices per modality, the vowels side by side.
std::string MarkdownConfusions(const Analysis& a) {
  const AnswerSet& in = a.answers;
  std::string md =
      "\n## Confusion matrices\n\nCounts over all noise levels and participants; rows = the "
      "consonant presented, columns = the response; score = share of the consonant's trials "
      "identified (time-outs count as wrong; they are in the `timeouts` column of "
      "`confusion.csv`, not in the counts).\n";
  for (Modality mod : ModalitiesPresent(a)) {
    std::vector<const ConfusionMatrix*> ms;
    for (const ConfusionMatrix& m : a.confusions)
      if (m.modality == mod) ms.push_back(&m);
    md += "\n### " + std::string(ModalityName(mod)) + "\n\n|  |";
    std::string rule = "|---|";
    for (const ConfusionMatrix* m : ms) {
      for (std::size_t j = 0; j < m->consonants.size(); ++j) {
        md += " " + (j == 0 ? "/" + m->vowel + "/ " : std::string()) + m->consonants[j] + " |";
        rule += "---|";
      }
      md += " score |";
      rule += "---|";
    }
    md += "\n" + rule + "\n";
    for (std::size_t i = 0; i < in.consonants.size(); ++i) {
      md += "| " + in.consonants[i] + " |";
      for (const ConfusionMatrix* m : ms) {
        for (int count : m->counts[i]) md += " " + std::to_string(count) + " |";
        md += " " + (m->trials[i] > 0 ? Percent(m->Score(i), 1) : std::string("-")) + " |";
      }
      md += "\n";
    }
    md += "\n![" + std::string(ModalityName(mod)) + " confusion matrices](confusion_" +
          std::string(ModalityName(mod)) + ".svg)\n";
  }
  return md;
}

// C_RV per noise level.
std::string MarkdownVisualContribution(const Analysis& a) {
  std::string md =
      "\n## Relative visual contribution\n\nC_RV = 1 - (C_N - C_S) / (1 - C_A) (Ouni et al. "
      "2007): C_N = HAV, C_S = AAV, C_A = mean of HAO and AAO (mean scores over "
      "participants, as proportions).\n\n| noise | C_N | C_S | C_A | C_RV "
      "|\n|---|---|---|---|---|\n";
  for (const VisualContribution& v : a.visual_contribution) {
    const auto cell = [](const std::optional<double>& x) { return x ? Fixed(*x, 4) : "-"; };
    md += "| " + SnrLabel(v.snr) + " | " + cell(v.c_n) + " | " + cell(v.c_s) + " | " + cell(v.c_a) +
          " | " + (v.c_rv ? Fixed(*v.c_rv, 3) : v.note) + " |\n";
  }
  return md;
}

// Each group's repeated-measures ANOVA, or why it was refused.
std::string MarkdownAnova(const Analysis& a) {
  std::string md =
      "\n## Repeated-measures ANOVA\n\nPer group, on the cell scores (proportions correct), "
      "within-subject factors modality, vowel and noise; each effect against its own subject "
      "x effect error. GG = Greenhouse-Geisser epsilon with its corrected df and p (1 where "
      "the effect has one df); Mauchly's W tests sphericity.\n";
  for (const GroupAnova& g : a.anovas) {
    md += "\n### Group " + g.group + "\n\n";
    if (!g.ran) {
      md += "**" + g.refusal + ".**\n";
      continue;
    }
    md +=
        "| effect | F | df | p | partial eta^2 | GG epsilon | GG df | GG p | Mauchly W | "
        "Mauchly p |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const AnovaEffect& e : g.effects) {
      md += "| " + e.name + " | " + (e.f ? Fixed(*e.f, 2) : std::string("-")) + " | " +
            Num(e.df_num, 4) + ", " + Num(e.df_den, 4) + " | " + PValue(e.p) + " | " +
            Fixed(e.partial_eta2, 3) + " | " + Fixed(e.gg_epsilon, 3) + " | " +
            Fixed(e.gg_epsilon * e.df_num, 2) + ", " + Fixed(e.gg_epsilon * e.df_den, 2) + " | " +
            PValue(e.gg_p) + " | " + (e.mauchly ? Fixed(e.mauchly->w, 3) : std::string("-")) +
            " | " + (e.mauchly ? PValue(e.mauchly->p) : std::string("-")) + " |\n";
    }
    for (const AnovaEffect& e : g.effects)
      if (!e.mauchly_note.empty()) md += "\n- " + e.name + ": " + e.mauchly_note;
    for (const AnovaEffect& e : g.effects)
      if (!e.f) md += "\n- " + e.name + ": no error variance, F undefined";
    md += "\n";
  }
  return md;
}

std::string ReportMarkdown(const Analysis& a) {
  return MarkdownInput(a) + MarkdownDesign(a) + MarkdownScores(a) + MarkdownConfusions(a) +
         MarkdownVisualContribution(a) + MarkdownAnova(a) +
         "\nTables: `scores_*.csv`, `confusion.csv`, `visual_contribution.csv`, `anova.csv`.\n";
}

}  // namespace

constexpr const char* kRefusal = "choose a new report folder";

void CheckReportFolder(const fs::path& output) { CheckFolderFree(output, kRefusal); }

void WriteReport(const Analysis& a, const fs::path& output) {
  StagingFolder folder(output, kRefusal);
  const fs::path& staging = folder.staging();
  const auto write = [&](const std::string& name, const std::string& text) {
    WriteFileAtomically(staging / name, text);
  };
  write("scores_participants.csv", ParticipantsCsv(a));
  write("scores_modality.csv", SummaryCsv(a.by_modality, kByModality));
  write("scores_modality_snr.csv", SummaryCsv(a.by_modality_snr, kByModality | kBySnr));
  write("scores_modality_vowel.csv", SummaryCsv(a.by_modality_vowel, kByModality | kByVowel));
  write("scores_modality_vowel_snr.csv",
        SummaryCsv(a.by_modality_vowel_snr, kByModality | kByVowel | kBySnr));
  write("confusion.csv", ConfusionCsv(a));
  write("visual_contribution.csv", VisualContributionCsv(a));
  write("anova.csv", AnovaCsv(a));
  write("scores_by_snr.svg", ScoreBySnrSvg(a));
  for (Modality m : ModalitiesPresent(a))
    write("confusion_" + std::string(ModalityName(m)) + ".svg", ConfusionSvg(a, m));
  write("report.md", ReportMarkdown(a));
  folder.Commit();
}

std::string FormatSummary(const Analysis& a) {
  std::string s = std::to_string(a.answers.answers.size()) + " trials (" +
                  std::to_string(a.answers.practice_rows) + " practice rows ignored, " +
                  std::to_string(a.answers.timeouts) +
                  " time-outs counted as wrong and left out of the confusion matrices)\n";
  for (const ScoreSummary& m : a.by_modality)
    s += "  " + std::string(ModalityName(*m.modality)) + ": " + MeanSd(m) + " % correct, " +
         std::to_string(m.participants) + " participants\n";
  for (const VisualContribution& v : a.visual_contribution)
    s += "  C_RV " + SnrLabel(v.snr) + ": " + (v.c_rv ? Fixed(*v.c_rv, 3) : v.note) + "\n";
  for (const GroupAnova& g : a.anovas) {
    if (!g.ran) {
      s += "  ANOVA " + g.group + ": " + g.refusal + "\n";
      for (const std::string& p : g.design_problems) s += "    " + p + "\n";
    } else {
      s += "  ANOVA " + g.group + ":";
      for (const AnovaEffect& e : g.effects)
        if (e.factors.size() == 1)
          s += " " + e.name + " F(" + Num(e.df_num, 4) + "," + Num(e.df_den, 4) +
               ")=" + (e.f ? Fixed(*e.f, 2) : "-") + " p" +
               (e.p && *e.p < 0.001 ? std::string(" < .001") : "=" + PValue(e.p)) + ";";
      s += "\n";
    }
  }
  return s;
}

}  // namespace avp::analysis
