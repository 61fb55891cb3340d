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

std::string PsychometricCsv(const Analysis& a) {
  std::string out =
      "group,participant,modality,levels,trials,floor,threshold_db,threshold_se,threshold_low,"
      "threshold_high,slope_per_db,slope_se,slope_low,slope_high,slope_at_threshold,lapse,"
      "lapse_se,usable,threshold_boot_low,threshold_boot_high,slope_boot_low,slope_boot_high,"
      "bootstrap_usable,bootstrap_steep,note\n";
  for (const ParticipantPsychometric& p : a.psychometric) {
    const PsychometricFit& f = p.fit;
    const auto low = [](const std::optional<Interval>& i) {
      return i ? Num(i->low) : std::string();
    };
    const auto high = [](const std::optional<Interval>& i) {
      return i ? Num(i->high) : std::string();
    };
    out += CsvCell(p.group) + "," + CsvCell(p.participant) + "," +
           std::string(ModalityName(p.modality)) + "," + std::to_string(f.levels) + "," +
           std::to_string(f.trials) + "," + Num(f.floor) + "," +
           (f.usable ? Num(f.threshold_db) : "") + "," + Num(f.threshold_se) + "," +
           low(f.threshold_ci) + "," + high(f.threshold_ci) + "," +
           (f.usable ? Num(f.slope_per_db) : "") + "," + Num(f.slope_se) + "," + low(f.slope_ci) +
           "," + high(f.slope_ci) + "," + (f.usable ? Num(f.SlopeAtThreshold()) : "") + "," +
           (f.usable ? Num(f.lapse) : "") + "," + Num(f.lapse_se) + "," + (f.usable ? "1" : "0") +
           "," + low(f.threshold_boot_ci) + "," + high(f.threshold_boot_ci) + "," +
           low(f.slope_boot_ci) + "," + high(f.slope_boot_ci) + "," +
           (f.threshold_samples.empty() ? "" : std::to_string(f.bootstrap_usable)) + "," +
           (f.threshold_samples.empty() ? "" : std::to_string(f.bootstrap_steep)) + "," +
           CsvCell(f.note) + "\n";
  }
  return out;
}

std::string AvBenefitCsv(const Analysis& a) {
  std::string out = "group,participant,auditory,visual,benefit_db,se,low,high,boot_low,boot_high\n";
  for (const AvBenefit& b : a.av_benefit)
    out += CsvCell(b.group) + "," + CsvCell(b.participant) + "," +
           std::string(ModalityName(b.auditory)) + "," + std::string(ModalityName(b.visual)) + "," +
           Num(b.benefit_db) + "," + Num(b.se) + "," + (b.ci ? Num(b.ci->low) : "") + "," +
           (b.ci ? Num(b.ci->high) : "") + "," + (b.boot_ci ? Num(b.boot_ci->low) : "") + "," +
           (b.boot_ci ? Num(b.boot_ci->high) : "") + "\n";
  return out;
}

std::string AvBenefitSummaryCsv(const Analysis& a) {
  std::string out = "auditory,visual,participants,mean_db,sd_db,low,high\n";
  for (const AvBenefitSummary& b : a.av_benefit_summary)
    out += std::string(ModalityName(b.auditory)) + "," + std::string(ModalityName(b.visual)) + "," +
           std::to_string(b.participants) + "," + Num(b.mean_db) + "," + Num(b.sd) + "," +
           (b.ci ? Num(b.ci->low) : "") + "," + (b.ci ? Num(b.ci->high) : "") + "\n";
  return out;
}

std::string GlmmFixedCsv(const GlmmResult& g) {
  std::string out = "term,estimate,se,z,p,odds_ratio,odds_ratio_low,odds_ratio_high\n";
  for (const FixedEffect& f : g.fixed)
    out += CsvCell(f.term) + "," + Num(f.estimate, 17) + "," + Num(f.se, 17) + "," + Num(f.z, 17) +
           "," + Num(f.p, 17) + "," + Num(f.odds_ratio) + "," + Num(f.odds_ratio_low) + "," +
           Num(f.odds_ratio_high) + "\n";
  return out;
}

std::string GlmmRandomCsv(const GlmmResult& g) {
  std::string out = "group,term,term2,variance,sd_or_corr\n";
  for (const RandomEffect& r : g.random)
    out += CsvCell(r.group) + "," + CsvCell(r.term) + "," + CsvCell(r.term2) + "," +
           Num(r.variance) + "," + Num(r.sd_or_corr) + "\n";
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

// The width a line of text takes in the figures' font (Helvetica/Arial), generously: 0.6 em a
// character, 0.65 em in bold (the fonts' average is nearer 0.5), so a figure sized by it never
// clips a title or label.
double TextWidth(const std::string& s, double font_size, bool bold = false) {
  return double(s.size()) * font_size * (bold ? 0.65 : 0.6);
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
  constexpr double kCell = 38, kGap = 70, kLeft = 60, kTop = 100;
  const double panel_width = kCell * (double(k) + 1.6);
  const std::string title = std::string(ModalityName(modality)) + ": confusion matrices";
  const std::string subtitle =
      "counts over noise levels and participants; shade = share of the consonant presented";
  const double title_width =
      std::max(TextWidth(title, 15, true), TextWidth(subtitle, 11)) + kLeft + 20;
  const int width =
      int(std::ceil(std::max(kLeft + double(panels.size()) * (panel_width + kGap), title_width)));
  const int height = int(kTop + kCell * double(k) + 24);
  std::string svg = SvgOpen(width, height);
  svg += Text(kLeft, 22, title, "font-size=\"15\" font-weight=\"bold\"");
  svg += Text(kLeft, 38, subtitle, "font-size=\"11\" fill=\"#555\"");
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const ConfusionMatrix& m = *panels[p];
    const double x0 = kLeft + double(p) * (panel_width + kGap);
    svg += Text(x0 + kCell * double(k) / 2, 56, "/" + m.vowel + "/",
                "text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\"");
    svg += Text(x0 + kCell * double(k) / 2, 72, "response", "text-anchor=\"middle\" fill=\"#555\"");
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

std::string PsychometricSvg(const Analysis& a) {
  std::vector<Modality> modalities;
  for (Modality m : ModalitiesPresent(a)) modalities.push_back(m);
  std::vector<double> dbs;
  for (const Snr& s : SnrLevels(a))
    if (s) dbs.push_back(*s);
  const double lo = dbs.empty() ? -20 : *std::min_element(dbs.begin(), dbs.end()) - 3;
  const double hi = dbs.empty() ? 0 : *std::max_element(dbs.begin(), dbs.end()) + 3;
  constexpr double kPlotW = 300, kPlotH = 210, kMarginL = 64, kMarginT = 92, kGapX = 70,
                   kGapY = 100;
  const int columns = modalities.size() > 1 ? 2 : 1;
  const int rows = int((modalities.size() + 1) / 2);
  const std::string title = "Psychometric functions: proportion correct against SNR";
  const std::string subtitle =
      "per participant: points = data (pooled over vowels), line = "
      "logistic fit with chance as its floor; tick = SRT";
  const double content_w = kMarginL + columns * kPlotW + (columns - 1) * kGapX + 30;
  const int width = int(std::ceil(std::max(
      content_w, 20 + std::max(TextWidth(title, 15, true), TextWidth(subtitle, 11)) + 20)));
  const int height = int(kMarginT + rows * kPlotH + (rows - 1) * kGapY + 80);
  std::string svg = SvgOpen(width, height);
  svg += Text(20, 22, title, "font-size=\"15\" font-weight=\"bold\"");
  svg += Text(20, 40, subtitle, "font-size=\"11\" fill=\"#555\"");
  for (std::size_t k = 0; k < modalities.size(); ++k) {
    const Modality m = modalities[k];
    const Style st = ModalityStyle(m);
    const double x0 = kMarginL + double(k % 2) * (kPlotW + kGapX);
    const double y0 = kMarginT + double(k / 2) * (kPlotH + kGapY);
    const auto x_of = [&](double db) { return x0 + kPlotW * (db - lo) / (hi - lo); };
    const auto y_of = [&](double p) { return y0 + kPlotH * (1 - p); };
    std::vector<const ParticipantPsychometric*> fits;
    std::vector<double> srts;
    for (const ParticipantPsychometric& p : a.psychometric)
      if (p.modality == m) {
        fits.push_back(&p);
        if (p.fit.usable) srts.push_back(p.fit.threshold_db);
      }
    std::string heading = std::string(ModalityName(m)) + ": " + std::to_string(srts.size()) +
                          " of " + std::to_string(fits.size()) + " fitted";
    if (!srts.empty()) {
      double mean = 0;
      for (double v : srts) mean += v / double(srts.size());
      heading += ", mean SRT " + Fixed(mean, 1) + " dB";
    }
    svg += Text(x0, y0 - 14, heading, "font-size=\"13\" font-weight=\"bold\"");
    for (int t = 0; t <= 100; t += 20) {
      const double y = y_of(t / 100.0);
      if (t > 0) svg += Line(x0, y, x0 + kPlotW, y, "stroke=\"#e3e3e3\" stroke-width=\"1\"");
      svg += Text(x0 - 7, y + 4, std::to_string(t), "text-anchor=\"end\" font-size=\"11\"");
    }
    for (double db : dbs) {
      svg += Line(x_of(db), y0 + kPlotH, x_of(db), y0 + kPlotH + 4, "stroke=\"#333\"");
      svg += Text(x_of(db), y0 + kPlotH + 17, SnrCell(Snr(db)),
                  "text-anchor=\"middle\" font-size=\"11\"");
    }
    svg += Line(x0, y0, x0, y0 + kPlotH, "stroke=\"#333\" stroke-width=\"1.2\"");
    svg += Line(x0, y0 + kPlotH, x0 + kPlotW, y0 + kPlotH, "stroke=\"#333\" stroke-width=\"1.2\"");
    svg += Text(x0 + kPlotW / 2, y0 + kPlotH + 36, "SNR (dB)", "text-anchor=\"middle\"");
    const double ym = y0 + kPlotH / 2;
    svg += Text(x0 - 36, ym, "% correct",
                "text-anchor=\"middle\" transform=\"rotate(-90 " + Fixed(x0 - 36, 1) + " " +
                    Fixed(ym, 1) + ")\"");
    svg += Line(x0, y_of(a.chance), x0 + kPlotW, y_of(a.chance),
                "stroke=\"#777\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\"");
    for (const ParticipantPsychometric* p : fits) {
      const PsychometricFit& f = p->fit;
      if (f.usable) {
        std::string path;
        for (int i = 0; i <= 80; ++i) {
          const double db = lo + (hi - lo) * i / 80.0;
          const double y =
              y_of(PsychometricValue(Snr(db), f.threshold_db, f.slope_per_db, f.floor, f.lapse));
          path += (i == 0 ? "M" : " L") + Fixed(x_of(db), 1) + "," + Fixed(y, 1);
        }
        svg += "<path d=\"" + path + "\" fill=\"none\" stroke=\"" + st.colour +
               "\" stroke-width=\"1.3\" stroke-opacity=\"0.75\"/>\n";
        if (f.threshold_db >= lo && f.threshold_db <= hi) {
          const double y = y_of(f.floor + (1 - f.floor - f.lapse) / 2);
          svg += Line(x_of(f.threshold_db), y - 5, x_of(f.threshold_db), y + 5,
                      "stroke=\"" + std::string(st.colour) + "\" stroke-width=\"1.5\"");
        }
      }
      for (const LevelCount& l : p->levels)
        if (l.snr && l.trials > 0) {
          svg += Marker(st, x_of(*l.snr), y_of(double(l.correct) / l.trials)) + "\n";
        }
    }
  }
  // Legend: chance.
  const double ly = height - 12;
  svg +=
      Line(20, ly - 4, 48, ly - 4, "stroke=\"#777\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\"");
  svg += Text(54, ly, "chance (" + Fixed(100 * a.chance, 0) + "%): the floor of every fit",
              "font-size=\"11\" fill=\"#555\"");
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

// What one row's C_RV says, in words.
std::string CrvMeaning(const VisualContribution& v) {
  if (!v.c_rv) return "undefined: " + v.note;
  const double c = *v.c_rv;
  if (std::abs(c - 1) < 5e-4) return "the avatar's face helps as much as the human's";
  if (c > 1) return "above 1: the avatar's face helps more than the human's (C_S > C_N)";
  if (c >= 0)
    return "the avatar's face falls short of the human's by " + Percent(1 - c, 0) +
           "% of the room audio leaves";
  return "below 0: the avatar's shortfall exceeds the whole room audio leaves (1 - C_A)";
}

// "[low, high]", "[low, inf)" for one without an upper end, or "-" without an interval.
std::string BareInterval(const std::optional<Interval>& ci, int decimals) {
  if (!ci) return "-";
  if (std::isinf(ci->high)) return "[" + Fixed(ci->low, decimals) + ", inf)";
  return "[" + Fixed(ci->low, decimals) + ", " + Fixed(ci->high, decimals) + "]";
}

std::string WithInterval(double value, const std::optional<Interval>& ci, int decimals) {
  std::string s = Fixed(value, decimals);
  if (ci) s += " [" + Fixed(ci->low, decimals) + ", " + Fixed(ci->high, decimals) + "]";
  return s;
}

// Psychometric functions per participant and modality, and the audiovisual benefit.
std::string MarkdownPsychometric(const Analysis& a) {
  const PsychometricOptions& o = a.psychometric_options;
  const std::string level = Fixed(100 * o.confidence, 0) + "%";
  std::string md =
      "\n## Psychometric functions\n\nPer participant and modality, trials pooled over vowels: "
      "psi(x) = gamma + (1 - gamma - lambda) / (1 + exp(-beta (x - SRT))), x the SNR in dB, "
      "fitted by maximum likelihood (binomial). The floor gamma is chance (" +
      Percent(o.floor, 1) + "%); " +
      (o.max_lapse ? "the lapse rate lambda is fitted in [0, " + Num(*o.max_lapse, 4) +
                         "] (Clear trials, where psi = 1 - lambda, inform it)"
                   : std::string("no lapse rate (lambda = 0: the ceiling is 100%), so Clear "
                                 "trials are left out")) +
      ". **SRT** (speech reception threshold) = the SNR where psi is midway between floor and "
      "ceiling; **beta** = the logistic's slope parameter (1/dB); the slope of psi at the SRT "
      "is (1 - gamma - lambda) beta / 4 (%/dB below). Intervals: " +
      level + " Wald, from the observed information" +
      (o.bootstrap > 0
           ? ", and " + level + " parametric bootstrap percentile intervals (" +
                 std::to_string(o.bootstrap) +
                 " samples: counts drawn from the fitted function at each tested SNR with its "
                 "trials, refitted), which are the ones to read with few trials per level: "
                 "they follow the skew of the threshold's sampling distribution"
           : std::string()) +
      ".\n\n";
  if (!a.psychometric_note.empty()) return md + a.psychometric_note + "\n";
  md += "| group | participant | modality | SRT dB [" + level +
        " CI] | SRT bootstrap CI | beta /dB [" + level +
        " CI] | beta bootstrap CI | slope at SRT %/dB | lapse | note |\n" +
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ParticipantPsychometric& p : a.psychometric) {
    const PsychometricFit& f = p.fit;
    md += "| " + p.group + " | " + p.participant + " | " + std::string(ModalityName(p.modality)) +
          " | " + (f.usable ? WithInterval(f.threshold_db, f.threshold_ci, 2) : "-") + " | " +
          BareInterval(f.threshold_boot_ci, 2) + " | " +
          (f.usable ? WithInterval(f.slope_per_db, f.slope_ci, 3) : "-") + " | " +
          BareInterval(f.slope_boot_ci, 3) + " | " +
          (f.usable ? Fixed(100 * f.SlopeAtThreshold(), 2) : "-") + " | " +
          (f.usable ? Fixed(f.lapse, 3) : "-") + " | " + (f.note.empty() ? "" : f.note) + " |\n";
  }
  md += "\n![Psychometric functions](psychometric.svg)\n";
  md +=
      "\n### Audiovisual benefit\n\nSRT(auditory-only) - SRT(audiovisual) of the same face, in "
      "dB: positive = seeing the face lets the participant identify at a lower SNR. Per "
      "participant with both fits usable (interval: the two fits taken as independent), then "
      "the mean over participants with its t interval.\n\n";
  if (a.av_benefit.empty())
    return md + "No participant has usable fits in both modalities of a face.\n";
  md += "| face | participants | mean benefit dB [" + level + " CI] | SD |\n|---|---|---|---|\n";
  for (const AvBenefitSummary& b : a.av_benefit_summary)
    md += "| " + std::string(ModalityName(b.auditory)) + " -> " +
          std::string(ModalityName(b.visual)) + " | " + std::to_string(b.participants) + " | " +
          WithInterval(b.mean_db, b.ci, 2) + " | " + (b.sd ? Fixed(*b.sd, 2) : "-") + " |\n";
  md += "\n| group | participant | face | benefit dB [" + level +
        " CI] | bootstrap CI |\n|---|---|---|---|---|\n";
  for (const AvBenefit& b : a.av_benefit)
    md += "| " + b.group + " | " + b.participant + " | " + std::string(ModalityName(b.auditory)) +
          " -> " + std::string(ModalityName(b.visual)) + " | " +
          WithInterval(b.benefit_db, b.ci, 2) + " | " + BareInterval(b.boot_ci, 2) + " |\n";
  md += "\nTables: `psychometric.csv`, `av_benefit.csv`, `av_benefit_summary.csv`.\n";
  return md;
}

// The logistic mixed model, when it was fitted.
std::string MarkdownGlmm(const Analysis& a) {
  if (!a.glmm) return "";
  const GlmmResult& g = *a.glmm;
  const std::string level = Fixed(100 * a.psychometric_options.confidence, 0) + "%";
  std::string md =
      "\n## Logistic mixed model\n\nTrial correctness (a time-out is wrong) by R's lme4 " +
      g.lme4_version + " (R " + g.r_version + ", glmer, binomial logit, Laplace, bobyqa) on " +
      std::to_string(g.observations) + " trials:\n\n    " + g.formula +
      "\n\nTreatment contrasts: each estimate is a log odds ratio against the reference levels "
      "(the first modality in HAO, HAV, AAO, AAV order; Clear or the highest SNR; the first "
      "vowel), an interaction is what its cell adds beyond its main effects. `view` = 1 for an "
      "audiovisual modality. Random structures tried, richest first, the first that converged "
      "without a warning and not singular kept:\n\n";
  for (const GlmmAttempt& t : g.attempts)
    md += "- `" + t.random + "`: " + t.status + (t.message.empty() ? "" : " (" + t.message + ")") +
          "\n";
  md += g.converged ? "\nThe model reported converged.\n"
                    : "\n**No random structure converged cleanly**: the simplest that fitted is "
                      "reported, with its warnings; read its estimates with care.\n";
  for (const std::string& w : g.warnings) md += "- warning: " + w + "\n";
  md += "\n| term | estimate | SE | z | p | odds ratio [" + level +
        " CI] |\n|---|---|---|---|---|---|\n";
  for (const FixedEffect& f : g.fixed)
    md += "| " + f.term + " | " + Fixed(f.estimate, 3) + " | " + Fixed(f.se, 3) + " | " +
          Fixed(f.z, 2) + " | " + PValue(f.p) + " | " + Num(f.odds_ratio, 3) + " [" +
          Num(f.odds_ratio_low, 3) + ", " + Num(f.odds_ratio_high, 3) + "] |\n";
  md += "\n| group | term | variance | SD |\n|---|---|---|---|\n";
  for (const RandomEffect& r : g.random)
    if (r.term2.empty())
      md += "| " + r.group + " | " + r.term + " | " + Fixed(r.variance, 4) + " | " +
            Fixed(r.sd_or_corr, 4) + " |\n";
  for (const RandomEffect& r : g.random)
    if (!r.term2.empty())
      md += "\nCorrelation of " + r.term + " and " + r.term2 + " over " + r.group + ": " +
            Fixed(r.sd_or_corr, 3) + ".\n";
  md +=
      "\nTables: `glmm_fixed.csv` (full precision), `glmm_random.csv`; the trials it was fitted "
      "on, `glmm_trials.csv`, and the script, `glmm.R`: `Rscript glmm.R glmm_trials.csv DIR` "
      "fits it again.\n";
  return md;
}

// C_RV per noise level.
std::string MarkdownVisualContribution(const Analysis& a) {
  std::string md =
      "\n## Relative visual contribution\n\nC_RV = 1 - (C_N - C_S) / (1 - C_A) (Ouni et al. "
      "2007): C_N = HAV, C_S = AAV, C_A = mean of HAO and AAO (mean scores over "
      "participants, as proportions). It is the avatar's visual benefit measured against the "
      "human's, on the scale of what audio alone leaves to gain: 1 = the avatar's face helps "
      "as much as the human's; above 1 = it helps more (C_S > C_N, which at a level where both "
      "faces help little can be noise); 0 = its shortfall equals the whole room above "
      "audio-only (1 - C_A); below 0 = larger still. It is undefined where C_A = 1 (audio alone "
      "is perfect, as it often is in Clear: there is no visual contribution to share) or where "
      "a modality is missing.\n\n| noise | C_N | C_S | C_A | C_RV | what it says "
      "|\n|---|---|---|---|---|---|\n";
  for (const VisualContribution& v : a.visual_contribution) {
    const auto cell = [](const std::optional<double>& x) { return x ? Fixed(*x, 4) : "-"; };
    md += "| " + SnrLabel(v.snr) + " | " + cell(v.c_n) + " | " + cell(v.c_s) + " | " + cell(v.c_a) +
          " | " + (v.c_rv ? Fixed(*v.c_rv, 3) : "-") + " | " + CrvMeaning(v) + " |\n";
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
         MarkdownVisualContribution(a) + MarkdownAnova(a) + MarkdownPsychometric(a) +
         MarkdownGlmm(a) +
         "\nTables: `scores_*.csv`, `confusion.csv`, `visual_contribution.csv`, `anova.csv`, "
         "`psychometric.csv`, `av_benefit*.csv`" +
         (a.glmm ? ", `glmm_*.csv`" : "") + ".\n";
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
  write("psychometric.csv", PsychometricCsv(a));
  write("av_benefit.csv", AvBenefitCsv(a));
  write("av_benefit_summary.csv", AvBenefitSummaryCsv(a));
  if (a.glmm) {
    write("glmm_fixed.csv", GlmmFixedCsv(*a.glmm));
    write("glmm_random.csv", GlmmRandomCsv(*a.glmm));
    write("glmm_trials.csv", a.glmm->trials_csv);
    write("glmm.R", std::string(GlmmScript()));
  }
  write("scores_by_snr.svg", ScoreBySnrSvg(a));
  write("psychometric.svg", PsychometricSvg(a));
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
  if (!a.psychometric.empty()) {
    int usable = 0;
    for (const ParticipantPsychometric& p : a.psychometric) usable += p.fit.usable;
    s += "  psychometric functions: " + std::to_string(usable) + " of " +
         std::to_string(a.psychometric.size()) + " participant x modality fits usable\n";
  }
  for (const AvBenefitSummary& b : a.av_benefit_summary)
    s += "  AV benefit " + std::string(ModalityName(b.auditory)) + " -> " +
         std::string(ModalityName(b.visual)) + ": " + Fixed(b.mean_db, 2) + " dB" +
         (b.ci ? " [" + Fixed(b.ci->low, 2) + ", " + Fixed(b.ci->high, 2) + "]" : std::string()) +
         ", " + std::to_string(b.participants) + " participants\n";
  if (a.glmm)
    s +=
        "  GLMM: " + a.glmm->formula + (a.glmm->converged ? "" : " (not converged cleanly)") + "\n";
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
