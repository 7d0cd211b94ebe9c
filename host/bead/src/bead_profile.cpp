// The bead along the path (bead_profile.h).
#include "autoseal/bead/bead_profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace autoseal::bead {

void BeadProfile::start(BeadPoint at) {
  *this = BeadProfile();
  started_ = true;
  last_ = at;
  bins_.push_back({0, 0, at});
}

void BeadProfile::deposit(BeadPoint at, double volume_mm3) {
  if (!started_) return;
  if (ended_) {
    after_end_mm3_ += volume_mm3;
    bins_.back().volume_mm3 += volume_mm3;
    return;
  }
  // The step's material is laid evenly along the stretch the carriage covered meanwhile (all of
  // it in the current bin when it stood still).
  const double from = s_mm_;
  const double moved = std::hypot(at.x_mm - last_.x_mm, at.y_mm - last_.y_mm);
  const BeadPoint before = last_;
  s_mm_ += moved;
  last_ = at;
  if (moved <= 0) {
    bins_.back().volume_mm3 += volume_mm3;
    return;
  }
  double s = from;
  while (s < s_mm_) {
    const size_t bin = static_cast<size_t>(s / kBinMm);
    while (bins_.size() <= bin) {
      const double t = (static_cast<double>(bins_.size()) * kBinMm - from) / moved;
      bins_.push_back({static_cast<double>(bins_.size()) * kBinMm, 0,
                       {before.x_mm + t * (at.x_mm - before.x_mm), before.y_mm + t * (at.y_mm - before.y_mm)}});
    }
    const double end = std::min(s_mm_, static_cast<double>(bin + 1) * kBinMm);
    bins_[bin].volume_mm3 += volume_mm3 * (end - s) / moved;
    s = end;
  }
}

void BeadProfile::end_path() { ended_ = true; }

double BeadProfile::bin_length_mm(size_t i) const {
  if (i + 1 < bins_.size()) return kBinMm;
  return std::clamp(s_mm_ - bins_[i].s_mm, 1e-3, kBinMm);
}

std::vector<double> BeadProfile::ratios(double nominal) const {
  std::vector<double> r(bins_.size());
  for (size_t i = 0; i < bins_.size(); ++i) {
    r[i] = nominal > 0 ? bins_[i].volume_mm3 / bin_length_mm(i) / nominal : 0.0;
  }
  return r;
}

BeadFigures BeadProfile::figures(double nominal, bool closed) const {
  BeadFigures f;
  f.nominal_mm3_per_mm = nominal;
  f.length_mm = s_mm_;
  f.closed = closed;
  f.after_end_mm3 = after_end_mm3_;
  double total = 0;
  for (const BeadBin& b : bins_) total += b.volume_mm3;
  f.any = total > 0 && nominal > 0;
  if (!f.any) return f;
  // The volume deposited after the end stays in the last bin: a stop's blob.
  const size_t n = bins_.size();
  const std::vector<double> ratio = ratios(nominal);
  // A last bin shorter than a tenth of a bin says little about the bead's evenness; it still
  // counts for the closure.
  const size_t counted = (n > 1 && bin_length_mm(n - 1) < kBinMm / 10) ? n - 1 : n;
  double sum = 0, sum2 = 0;
  f.min_ratio = ratio[0];
  f.max_ratio = ratio[0];
  for (size_t i = 0; i < counted; ++i) {
    sum += ratio[i];
    sum2 += ratio[i] * ratio[i];
    f.min_ratio = std::min(f.min_ratio, ratio[i]);
    f.max_ratio = std::max(f.max_ratio, ratio[i]);
    if (ratio[i] > kBlobRatio) ++f.blobs;
    if (ratio[i] < kGapRatio) ++f.gaps;
  }
  const double mean = sum / static_cast<double>(counted);
  const double var = std::max(0.0, sum2 / static_cast<double>(counted) - mean * mean);
  f.cv = mean > 0 ? std::sqrt(var) / mean : 0;
  if (closed) {
    for (size_t i = 0; i < n; ++i) {
      const double s = bins_[i].s_mm;
      const bool near_start = s < kClosureMm || s + kBinMm > s_mm_ - kClosureMm;
      if (!near_start) continue;
      if (ratio[i] < kGapRatio) f.closure_gap_mm += bin_length_mm(i);
      if (ratio[i] > kBlobRatio) f.closure_excess_mm += bin_length_mm(i);
      f.closure_max_ratio = std::max(f.closure_max_ratio, ratio[i]);
    }
  }
  return f;
}

void BeadProfile::write_csv(const std::string& path, double nominal) const {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) throw std::runtime_error(path + ": cannot write the bead file");
  std::fprintf(out, "s_mm,volume_mm3_per_mm,ratio,x_mm,y_mm\n");
  const std::vector<double> ratio = ratios(nominal);
  for (size_t i = 0; i < bins_.size(); ++i) {
    const BeadBin& b = bins_[i];
    std::fprintf(out, "%.3f,%.5f,%.4f,%.3f,%.3f\n", b.s_mm, b.volume_mm3 / bin_length_mm(i), ratio[i],
                 b.at.x_mm, b.at.y_mm);
  }
  const bool failed = std::ferror(out) != 0;
  if (std::fclose(out) != 0 || failed) throw std::runtime_error(path + ": cannot write the bead file");
}

}  // namespace autoseal::bead
