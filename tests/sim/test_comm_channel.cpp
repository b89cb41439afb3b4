// CommChannel (src/sim/comm_channel.hpp): delay, jitter, iid and Gilbert–Elliott loss, the set-up
// exchange, counter-based randomness. Every broadcast carries its stamp and sender in its payload
// (v = stamp, theta = sender), so a received message says which broadcast it is.
#include "sim/comm_channel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace flockbox;

namespace {

std::vector<Broadcast> payload(long step, int n) {
  std::vector<Broadcast> b(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    b[static_cast<std::size_t>(j)].v = static_cast<double>(step);
    b[static_cast<std::size_t>(j)].theta = static_cast<double>(j);
    b[static_cast<std::size_t>(j)].grad = Vec2(static_cast<double>(step), static_cast<double>(j));
    // The flockbox relays ride the same message (issue 31: every message through the radio).
    b[static_cast<std::size_t>(j)].flow = Vec2(static_cast<double>(j), static_cast<double>(step));
    b[static_cast<std::size_t>(j)].hops = static_cast<int>(step);
  }
  return b;
}

CommDef def_of(int d, int J, double loss, double p_gb = 0.0, double p_bg = 1.0, std::uint64_t seed = 7) {
  return CommDef{.delay_steps = d, .delay_jitter_steps = J, .loss = loss, .p_gb = p_gb, .p_bg = p_bg, .seed = seed};
}

// One receive, checked for the payload's consistency: the held message is the broadcast of stamp
// step − age from sender j. Returns the age, or −1 when nothing has been heard.
int age_of(CommChannel& ch, long step, int i, int j) {
  int age = -99;
  const Broadcast* b = ch.receive(step, i, j, age);
  if (!b) return -1;
  EXPECT_GE(age, 0);
  EXPECT_EQ(b->v, static_cast<double>(step - age)) << "payload of another stamp, step " << step << " link " << i << "<-" << j;
  EXPECT_EQ(b->theta, static_cast<double>(j)) << "payload of another sender";
  EXPECT_EQ(b->grad, Vec2(static_cast<double>(step - age), static_cast<double>(j)));
  EXPECT_EQ(b->flow, Vec2(static_cast<double>(j), static_cast<double>(step - age))) << "relay of another stamp";
  EXPECT_EQ(b->hops, static_cast<int>(step - age)) << "relay of another stamp";
  return age;
}

// Per-link loss indicator on a delay-free channel: message `step` was lost iff the held age is > 0.
struct LossRuns {
  long messages = 0, lost = 0, runs = 0;
  double fraction() const { return static_cast<double>(lost) / static_cast<double>(messages); }
  double mean_run() const { return static_cast<double>(lost) / static_cast<double>(runs); }
};

LossRuns loss_runs(const CommDef& def, int n, long steps) {
  CommChannel ch(def, n);
  LossRuns r;
  std::vector<char> prev(static_cast<std::size_t>(n * n), 0);
  for (long t = 0; t < steps; ++t) {
    ch.broadcast(t, payload(t, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const int age = age_of(ch, t, i, j);
        if (t == 0) continue;  // the set-up exchange: every link holds step 0
        const bool lost = age > 0;
        char& p = prev[static_cast<std::size_t>(i * n + j)];
        ++r.messages;
        if (lost) ++r.lost;
        if (lost && !p) ++r.runs;
        p = lost;
      }
  }
  return r;
}

// Every answer of a 4-agent radio over 700 steps, folded into one number (FNV-1a): the held message's
// stamp and age per query, then sent() and delivered(). Links are queried with gaps: (i, j) is skipped on
// the steps where (step / 37 + i + j) % 5 == 0, and 0 <- 1 over steps 200-449 (longer than J and the
// burst chain's 64-stamp restart), so a link resumes after a gap with stamps it never looked at.
std::uint64_t answers_checksum(const CommDef& def) {
  const int n = 4;
  CommChannel ch(def, n);
  std::uint64_t h = 1469598103934665603ull;
  const auto fold = [&h](long x) { h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull; };
  std::vector<Broadcast> sent(static_cast<std::size_t>(n));
  for (long step = 0; step < 700; ++step) {
    for (int j = 0; j < n; ++j) sent[static_cast<std::size_t>(j)].v = static_cast<double>(step);
    ch.broadcast(step, sent);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j || (step / 37 + i + j) % 5 == 0 || (i == 0 && j == 1 && step >= 200 && step < 450)) continue;
        int age = -1;
        const Broadcast* b = ch.receive(step, i, j, age);
        fold(b ? static_cast<long>(b->v) : -1);
        fold(b ? age : -1);
      }
  }
  fold(ch.sent());
  fold(ch.delivered());
  return h;
}

}  // namespace

TEST(CommChannel, IdealChannelReturnsThisStepsBroadcastWithAgeZero) {
  const int n = 4;
  CommChannel ch(DefaultCommDef(), n);
  EXPECT_TRUE(ch.ideal());
  EXPECT_EQ(ch.mean_loss(), 0.0);
  for (long t = 0; t < 50; ++t) {
    ch.broadcast(t, payload(t, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j) {
          EXPECT_EQ(age_of(ch, t, i, j), 0) << "step " << t;
        }
  }
}

// Delay d: the set-up exchange (stamp 0) until step d, then exactly age d, for links in range at
// step 0; a link first queried later hears nothing until its first message arrives.
TEST(CommChannel, FixedDelayGivesExactlyAgeDAfterTheSetUpExchange) {
  const int n = 3, d = 4;
  CommChannel ch(def_of(d, 0, 0.0), n);
  EXPECT_FALSE(ch.ideal());
  CommChannel late(def_of(d, 0, 0.0), n);
  for (long t = 0; t < 40; ++t) {
    ch.broadcast(t, payload(t, n));
    late.broadcast(t, payload(t, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const int age = age_of(ch, t, i, j);
        if (t < d)
          EXPECT_EQ(age, t) << "before step d the set-up exchange (stamp 0) is held, step " << t;
        else
          EXPECT_EQ(age, d) << "step " << t;
      }
    // Receiver 0 of `late` starts listening to sender 1 at step 2 (no set-up exchange for it).
    if (t >= 2) {
      EXPECT_EQ(age_of(late, t, 0, 1), t < d ? -1 : d) << "late link, step " << t;
    }
  }
  EXPECT_EQ(ch.sent(), ch.delivered());
}

// Jitter: ages stay in [d, d + J] from step d on, every age in that range occurs, the held stamp never
// goes backwards although messages arrive out of order (a stamp is skipped and then arrives late).
TEST(CommChannel, JitterKeepsAgesInRangeAndTheNewestMessage) {
  const int n = 4, d = 2, J = 3;
  CommChannel ch(def_of(d, J, 0.0, 0.0, 1.0, 11), n);
  std::vector<long> held(static_cast<std::size_t>(n * n), -1);
  std::vector<long> seen(static_cast<std::size_t>(d + J + 1), 0);
  long skipped = 0;
  for (long t = 0; t < 2000; ++t) {
    ch.broadcast(t, payload(t, n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (i == j) continue;
        const int age = age_of(ch, t, i, j);
        ASSERT_GE(age, 0) << "links in range at step 0 always hold a message";
        if (t >= d) {
          ASSERT_GE(age, d) << "step " << t;
          ASSERT_LE(age, d + J) << "step " << t;
          ++seen[static_cast<std::size_t>(age)];
        }
        long& h = held[static_cast<std::size_t>(i * n + j)];
        const long stamp = t - age;
        ASSERT_GE(stamp, h) << "the held stamp went backwards at step " << t << ", link " << i << "<-" << j;
        if (stamp > h + 1 && h >= 0) ++skipped;
        h = stamp;
      }
  }
  for (int a = d; a <= d + J; ++a) EXPECT_GT(seen[static_cast<std::size_t>(a)], 0) << "age " << a << " never seen";
  EXPECT_GT(skipped, 0) << "no message ever overtook another: the jitter was not exercised";
  EXPECT_EQ(ch.sent(), ch.delivered());
}

// iid loss: the fraction lost over 12 links x 20000 messages is within 5 binomial standard deviations
// of `loss`, which is mean_loss().
TEST(CommChannel, IidLossRateMatchesLossAndMeanLoss) {
  const int n = 4;
  const long steps = 20000;
  for (double loss : {0.05, 0.3}) {
    SCOPED_TRACE("loss " + std::to_string(loss));
    const CommDef def = def_of(0, 0, loss, 0.0, 1.0, 3);
    CommChannel ch(def, n);
    EXPECT_NEAR(ch.mean_loss(), loss, 1e-15);
    for (long t = 0; t < steps; ++t) {
      ch.broadcast(t, payload(t, n));
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          if (i != j) (void)age_of(ch, t, i, j);
    }
    const long links = n * (n - 1);
    EXPECT_EQ(ch.sent(), links * steps) << "one message per link and step";
    const double m = static_cast<double>(ch.sent());
    const double frac = 1.0 - static_cast<double>(ch.delivered()) / m;
    const double sd = std::sqrt(loss * (1.0 - loss) / m);
    EXPECT_NEAR(frac, loss, 5.0 * sd);
    const LossRuns r = loss_runs(def, n, 5000);  // the receiver's view agrees with the counters
    EXPECT_NEAR(r.fraction(), loss, 5.0 * std::sqrt(loss * (1.0 - loss) / static_cast<double>(r.messages)));
    EXPECT_NEAR(r.mean_run(), 1.0 / (1.0 - loss), 0.1) << "iid losses come in geometric runs of mean 1/(1 - loss)";
  }
}

// Gilbert–Elliott: long-run loss π_bad = p_gb/(p_gb + p_bg) (= mean_loss()), in runs of mean 1/p_bg; with
// iid loss on top the fraction is mean_loss() = 1 − (1 − loss)(1 − π_bad).
TEST(CommChannel, GilbertElliottLossComesInRunsAtTheStationaryRate) {
  const int n = 6;
  const long steps = 10000;
  const double p_gb = 0.05, p_bg = 0.25, pi_bad = p_gb / (p_gb + p_bg);
  const CommDef burst = def_of(0, 0, 0.0, p_gb, p_bg, 5);
  EXPECT_DOUBLE_EQ(CommChannel(burst, n).mean_loss(), pi_bad);
  const LossRuns r = loss_runs(burst, n, steps);
  // Correlated samples: sd ≈ sqrt(π(1−π)(1+λ)/((1−λ)N)), λ = 1 − p_gb − p_bg, ≈ 0.0016 here.
  EXPECT_NEAR(r.fraction(), pi_bad, 0.01);
  EXPECT_NEAR(r.mean_run(), 1.0 / p_bg, 0.3) << r.runs << " runs";

  const LossRuns iid = loss_runs(def_of(0, 0, pi_bad, 0.0, 1.0, 5), n, steps);
  EXPECT_LT(iid.mean_run(), 1.5) << "the same mean loss without bursts";
  EXPECT_GT(r.mean_run(), 2.0 * iid.mean_run());

  const CommDef both = def_of(0, 0, 0.1, p_gb, p_bg, 5);
  const double ml = CommChannel(both, n).mean_loss();
  EXPECT_DOUBLE_EQ(ml, 1.0 - 0.9 * (1.0 - pi_bad));
  EXPECT_NEAR(loss_runs(both, n, steps).fraction(), ml, 0.012);
}

// Jitter beyond the 64-stamp loss history: with a Gilbert–Elliott chain that is practically never bad
// (p_gb = 1e-9), almost every message must still arrive. FAILS on 7fa601f: with J >= 64 (the loader
// accepts up to 1000) a message judged more than 64 stamps behind the link's chain is "lost"
// (lost(): back >= 64), so about a quarter of the messages are dropped while mean_loss() says 1e-9.
TEST(CommChannel, LongJitterWithBurstsLosesOnlyWhatTheChainLoses) {
  const int n = 2, J = 100;
  CommChannel ch(def_of(0, J, 0.0, 1e-9, 1.0, 9), n);
  EXPECT_NEAR(ch.mean_loss(), 0.0, 1e-8);
  for (long t = 0; t < 3000; ++t) {
    ch.broadcast(t, payload(t, n));
    (void)age_of(ch, t, 0, 1);
    (void)age_of(ch, t, 1, 0);
  }
  const double frac = 1.0 - static_cast<double>(ch.delivered()) / static_cast<double>(ch.sent());
  EXPECT_LT(frac, 0.01) << "delivered " << ch.delivered() << " of " << ch.sent() << " with mean_loss() = " << ch.mean_loss();
}

// Counter-based randomness: the same seed gives the same ages whatever the order in which receivers and
// senders are queried; another seed gives other ages.
TEST(CommChannel, SameSeedSameAgesWhateverTheQueryOrder) {
  const int n = 5;
  const long steps = 600;
  auto run = [&](std::uint64_t seed, bool shuffled) {
    CommChannel ch(def_of(1, 2, 0.1, 0.05, 0.3, seed), n);
    std::mt19937 perm(1234);
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j) pairs.emplace_back(i, j);
    std::vector<int> ages(static_cast<std::size_t>(steps * n * n), -2);
    for (long t = 0; t < steps; ++t) {
      ch.broadcast(t, payload(t, n));
      if (shuffled) std::shuffle(pairs.begin(), pairs.end(), perm);
      for (auto [i, j] : pairs) ages[static_cast<std::size_t>((t * n + i) * n + j)] = age_of(ch, t, i, j);
    }
    return std::pair{ages, std::pair{ch.sent(), ch.delivered()}};
  };
  const auto a = run(42, false), b = run(42, true), c = run(43, false);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, c.first) << "the seed does not reach the channel";
  // Not trivially equal: delay, jitter and loss made the ages vary.
  EXPECT_GT(*std::max_element(a.first.begin(), a.first.end()), 3);
}

TEST(CommChannel, BadParametersThrowNamingTheValue) {
  auto message = [](const CommDef& d, int agents = 3) {
    try {
      CommChannel ch(d, agents);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto has = [](const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; };
  EXPECT_TRUE(has(message(def_of(-1, 0, 0.0)), "delay_steps=-1")) << message(def_of(-1, 0, 0.0));
  EXPECT_TRUE(has(message(def_of(0, -2, 0.0)), "delay_jitter_steps=-2"));
  EXPECT_TRUE(has(message(def_of(0, 0, 1.0)), "loss=1 not in [0, 1)")) << message(def_of(0, 0, 1.0));
  EXPECT_TRUE(has(message(def_of(0, 0, -0.1)), "loss=-0.1"));
  EXPECT_TRUE(has(message(def_of(0, 0, std::nan(""))), "loss=nan"));
  EXPECT_TRUE(has(message(def_of(0, 0, 0.0, 1.5, 0.5)), "p_gb=1.5"));
  EXPECT_TRUE(has(message(def_of(0, 0, 0.0, 0.1, -0.5)), "p_bg=-0.5"));
  EXPECT_TRUE(has(message(def_of(0, 0, 0.0, 0.1, 0.0)), "p_bg=0 must be > 0 when p_gb > 0"));
  EXPECT_TRUE(has(message(def_of(0, 0, 0.0), -1), "agents=-1"));
  EXPECT_EQ(message(def_of(0, 0, 0.0, 0.0, 0.0)), "") << "p_bg = 0 without bursts is allowed";

  CommChannel ch(def_of(1, 0, 0.0), 3);
  EXPECT_THROW(ch.broadcast(0, payload(0, 2)), std::invalid_argument);  // wrong count
  ch.broadcast(0, payload(0, 3));
  EXPECT_THROW(ch.broadcast(2, payload(2, 3)), std::invalid_argument);  // skipped step
}

// Issue 34, item 3: a step used to cost O(min(step, d + J)) arrival draws per link (every stamp of the
// window looked at again), so 200 steps with J = 1000 took 7x those with J = 0 and the cost grew with the
// step number. Each stamp's arrival is now drawn once per link: at most one draw per link and step,
// however long the run and however large J (a link resuming after a gap draws the stamps it missed once).
TEST(CommChannel, ArrivalDrawsAreOnePerLinkAndStepWhateverTheJitter) {
  for (const int J : {0, 10, 1000}) {
    SCOPED_TRACE(J);
    const int n = 3;
    CommChannel ch(def_of(2, J, 0.1, 0.05, 0.3), n);
    long queries = 0;
    for (long t = 0; t < 1500; ++t) {
      ch.broadcast(t, payload(t, n));
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          if (i != j && !(i == 0 && j == 1 && t >= 300 && t < 900)) (void)age_of(ch, t, i, j), ++queries;
    }
    EXPECT_LE(ch.arrival_draws(), n * (n - 1) * 1500L) << "more than one arrival draw per link and stamp";
    EXPECT_GT(ch.arrival_draws(), queries * 9 / 10);
  }
}

// The same answers as before the change (the window looked at whole every step): the checksums were taken
// from the previous implementation (f935ebe) with this very function, over iid loss, bursts, J beyond the
// chain's 64-stamp ring and J = 1000, with gaps in the queries.
TEST(CommChannel, AnswersAreThoseOfTheWholeWindowScan) {
  EXPECT_EQ(answers_checksum(def_of(3, 0, 0.2)), 0x9cc3805d5c919fe5ull);
  EXPECT_EQ(answers_checksum(def_of(2, 100, 0.05, 0.05, 0.3)), 0x88d2a2973ef95d9aull);
  EXPECT_EQ(answers_checksum(def_of(5, 70, 0.0, 0.1, 0.2)), 0x5e732ce28269ff5eull);
  EXPECT_EQ(answers_checksum(def_of(0, 1000, 0.05, 0.02, 0.5)), 0x3c4d21cf7debd535ull);
  EXPECT_EQ(answers_checksum(def_of(1, 1000, 0.2)), 0xd4ee1c9960c645deull);
  EXPECT_EQ(answers_checksum(def_of(0, 5, 0.0, 0.3, 0.3, 11)), 0xbe3a12f64a75f44aull);
}
