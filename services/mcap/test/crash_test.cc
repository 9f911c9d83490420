// Crash tolerance: a writer SIGKILLed mid-run leaves a file from which Recover() keeps every
// message older than the open chunk.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "pivot/mcap/reader.h"
#include "pivot/mcap/recover.h"
#include "pivot/mcap/writer.h"
#include "test_util.h"

namespace pivot::mcap {
namespace {

using test::TempPath;

constexpr size_t kPayload = 1000;
constexpr uint64_t kChunkSize = 32 * 1024;

std::string Payload(uint64_t i) {
  std::string d(kPayload, '\0');
  for (size_t k = 0; k < kPayload; ++k) d[k] = char((i * 131 + k * 7) & 0xFF);
  return d;
}

// Child: writes message i with log_time i on one of two channels forever, telling the parent
// through the pipe after every 500 messages how many are written (i.e. passed to Write()).
[[noreturn]] void WriteForever(const std::string& path, int report_fd) {
  WriterOptions o;
  o.chunk_size = kChunkSize;
  o.profile = "x-pivot";
  Writer w(path, o);
  const uint16_t s = w.AddSchema("pivot::t::T", "omgidl", "module t { struct T { long a; }; };");
  const uint16_t a = w.AddChannel(s, "pivot/a", "cdr");
  const uint16_t b = w.AddChannel(s, "pivot/b", "cdr");
  w.WriteMetadata({"pivot", {{"version", "0.1.0"}, {"domain", "7"}}});
  for (uint64_t i = 0;; ++i) {
    const std::string d = Payload(i);
    w.Write(i % 3 ? a : b, i, i + 1, d.data(), d.size());
    if ((i + 1) % 500 == 0) {
      const uint64_t written = i + 1;
      if (::write(report_fd, &written, sizeof(written)) != sizeof(written)) ::_exit(3);
    }
  }
}

TEST(McapCrash, SigkillThenRecoverKeepsAllButTheOpenChunk) {
  const std::string path = TempPath("crash");
  const std::string out = TempPath("crash_recovered");
  std::remove(path.c_str());
  std::remove(out.c_str());
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    try {
      WriteForever(path, fds[1]);
    } catch (...) {
      ::_exit(2);
    }
  }
  ::close(fds[1]);
  // Kill once at least 20000 messages were written: the kill lands wherever the child is,
  // possibly inside a chunk's write().
  uint64_t written = 0;
  while (written < 20000) {
    ASSERT_EQ(::read(fds[0], &written, sizeof(written)), ssize_t(sizeof(written)));
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ::close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;

  // The default reader refuses the unfinished file with a clear message ...
  try {
    Reader r(path);
    FAIL() << "a killed writer's file has no footer";
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("Recover"), std::string::npos) << e.what();
  }
  // ... the lenient one reads it up to the last complete chunk ...
  ReaderOptions lenient;
  lenient.allow_truncated = true;
  Reader partial(path, lenient);
  EXPECT_TRUE(partial.truncated());
  EXPECT_EQ(partial.metadata().size(), 1u);

  // ... and Recover rewrites it with a summary.
  const RecoverSummary s = Recover(path, out);
  EXPECT_FALSE(s.input_complete);
  EXPECT_EQ(s.schemas, 1u);
  EXPECT_EQ(s.channels, 2u);
  EXPECT_EQ(s.metadata, 1u);
  EXPECT_EQ(s.chunks_discarded, 0u);
  EXPECT_GT(s.chunks_kept, 0u);
  EXPECT_EQ(s.bytes_discarded, s.input_bytes - s.stop_offset);
  // Everything but the open chunk survives: a chunk holds at most this many messages.
  const uint64_t per_chunk = kChunkSize / (kPayload + 31) + 1;
  EXPECT_GE(s.messages_kept + per_chunk, written)
      << "kept " << s.messages_kept << " of " << written << " written";

  Reader r(out);
  EXPECT_TRUE(r.has_summary());
  EXPECT_EQ(r.header().profile, "x-pivot");
  EXPECT_EQ(r.statistics().message_count, s.messages_kept);
  EXPECT_EQ(r.statistics().chunk_count, s.chunks_kept);
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].metadata.at("domain"), "7");
  // Exactly messages 0 .. kept-1, intact, in order.
  MessageCursor c = r.Messages();
  MessageView m;
  uint64_t i = 0;
  while (c.Next(&m)) {
    ASSERT_EQ(m.log_time, i);
    ASSERT_EQ(m.publish_time, i + 1);
    ASSERT_EQ(m.channel->topic, i % 3 ? "pivot/a" : "pivot/b");
    ASSERT_EQ(std::string(reinterpret_cast<const char*>(m.data), m.size), Payload(i)) << i;
    ++i;
  }
  EXPECT_EQ(i, s.messages_kept);
  EXPECT_EQ(test::ReadAll(partial).size(), s.messages_kept);
  std::remove(path.c_str());
  std::remove(out.c_str());
}

}  // namespace
}  // namespace pivot::mcap
