// Wilson intervals, Newcombe's paired-difference interval and McNemar's exact test.
// Written here rather than taken from a library: Debian has no small C++ statistics package with
// these three (Boost.Math has the binomial distribution but not the paired intervals), and each is a
// few lines of closed-form arithmetic checked in tests/report against published worked examples.
#include "sortsim/analysis/paired_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace sortsim::analysis {

RateInterval wilson_interval(long long successes, long long trials, double z) {
  if (successes < 0 || trials < 0 || successes > trials)
    throw std::invalid_argument("wilson_interval: need 0 <= successes <= trials, got " +
                                std::to_string(successes) + " of " + std::to_string(trials));
  RateInterval r;
  r.successes = successes;
  r.trials = trials;
  if (trials == 0) {
    r.rate = r.lo = r.hi = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const double n = static_cast<double>(trials);
  const double p = successes / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n));
  r.rate = p;
  // At k = 0 or k = n the bound is exactly 0 or 1; clamping removes rounding just outside.
  r.lo = successes == 0 ? 0.0 : std::max(0.0, centre - half);
  r.hi = successes == trials ? 1.0 : std::min(1.0, centre + half);
  return r;
}

void PairedTable::add(bool a_correct, bool b_correct) {
  if (a_correct && b_correct)
    ++both_correct;
  else if (a_correct)
    ++only_a_correct;
  else if (b_correct)
    ++only_b_correct;
  else
    ++both_wrong;
}

double mcnemar_exact_p(long long b, long long c) {
  if (b < 0 || c < 0) throw std::invalid_argument("mcnemar_exact_p: negative count");
  const long long n = b + c;
  if (n == 0) return 1.0;
  const long long k = std::min(b, c);
  // P[X <= k] for X ~ Bin(n, 1/2), summed in log space: n reaches tens of thousands in S2 runs,
  // where 0.5^n underflows.
  const double log_half_n = n * std::log(0.5);
  const double log_n_fact = std::lgamma(n + 1.0);
  double max_log = -std::numeric_limits<double>::infinity();
  std::vector<double> terms;
  terms.reserve(static_cast<size_t>(k + 1));
  for (long long i = 0; i <= k; ++i) {
    const double t = log_n_fact - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + log_half_n;
    terms.push_back(t);
    max_log = std::max(max_log, t);
  }
  double sum = 0.0;
  for (double t : terms) sum += std::exp(t - max_log);
  const double tail = std::exp(max_log) * sum;
  return std::min(1.0, 2.0 * tail);
}

PairedComparison compare_paired(const PairedTable& t, double z) {
  PairedComparison r;
  r.table = t;
  const long long n = t.pairs();
  const long long a = t.both_correct, b = t.only_a_correct, c = t.only_b_correct, d = t.both_wrong;
  r.mcnemar_p = mcnemar_exact_p(b, c);
  if (n == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.rate_a = r.rate_b = r.difference = r.difference_lo = r.difference_hi = nan;
    return r;
  }
  const RateInterval w1 = wilson_interval(a + b, n, z);
  const RateInterval w2 = wilson_interval(a + c, n, z);
  r.rate_a = w1.rate;
  r.rate_b = w2.rate;
  r.difference = w1.rate - w2.rate;
  // Correlation of the two margins as Newcombe (1998) defines it for method 10: the phi
  // coefficient with a continuity correction, A = ad - bc; phi = (A - n/2)/sqrt(...) if A > n/2,
  // 0 if 0 <= A <= n/2, A/sqrt(...) if A < 0; 0 where a margin is empty (the formula's 0/0).
  const double denom = std::sqrt(static_cast<double>(a + b) * static_cast<double>(c + d) *
                                 static_cast<double>(a + c) * static_cast<double>(b + d));
  const double A = static_cast<double>(a) * d - static_cast<double>(b) * c;
  double phi = 0.0;
  if (denom > 0) {
    if (A > n / 2.0)
      phi = (A - n / 2.0) / denom;
    else if (A < 0)
      phi = A / denom;
  }
  const double dl1 = w1.rate - w1.lo, du1 = w1.hi - w1.rate;
  const double dl2 = w2.rate - w2.lo, du2 = w2.hi - w2.rate;
  const double delta = std::sqrt(std::max(0.0, dl1 * dl1 - 2 * phi * dl1 * du2 + du2 * du2));
  const double eps = std::sqrt(std::max(0.0, du1 * du1 - 2 * phi * du1 * dl2 + dl2 * dl2));
  r.difference_lo = std::max(-1.0, r.difference - delta);
  r.difference_hi = std::min(1.0, r.difference + eps);
  return r;
}

std::string paired_statistics_method() {
  return "Rates: 95 % Wilson score intervals on counts pooled over seeds (particles treated as "
         "independent trials). Paired differences between two algorithms use only particles that "
         "both runs of the same scenario and seed evaluated (the k-th particle of each class in "
         "both, which the feeder draws from the class's own stream; lost or unsettled particles "
         "left out); difference of rates with Newcombe's (1998) hybrid score interval for paired "
         "proportions (method 10); p-value from McNemar's exact test (two-sided binomial test on "
         "the discordant pairs).";
}

}  // namespace sortsim::analysis
