#include "sim/interrupt.hpp"

#include <gtest/gtest.h>
#include <signal.h>

using namespace flockbox;

TEST(Interrupt, GuardRecordsTheSignalAndRestoresTheHandlers) {
  struct sigaction before {};
  ::sigaction(SIGTERM, nullptr, &before);
  {
    InterruptGuard outer;
    EXPECT_EQ(interrupt_signal(), 0);
    {
      InterruptGuard inner;  // nested: shares the outer guard's handlers and flag
      ::raise(SIGTERM);      // recorded, not fatal
      EXPECT_EQ(interrupt_signal(), SIGTERM);
    }
    EXPECT_EQ(interrupt_signal(), SIGTERM) << "the inner guard must not clear the outer one's flag";
  }
  EXPECT_EQ(interrupt_signal(), 0);
  struct sigaction after {};
  ::sigaction(SIGTERM, nullptr, &after);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
  const Interrupted e(SIGINT, "x");
  EXPECT_EQ(e.exit_code(), 130);
  EXPECT_EQ(signal_name(SIGTERM), "SIGTERM");
}
