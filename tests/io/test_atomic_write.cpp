// Atomic writes: no temporary file left behind, the old file intact when writing fails,
// the input never overwritten (by any of its names).
#include "io/io_test_support.hpp"

#include <pointjet/io.hpp>

#include <filesystem>
#include <ostream>

#include <sys/stat.h>

using namespace pointjet;

TEST(AtomicWrite, WritesTheFileAndLeavesNoTemporary) {
  iotest::TempDir dir;
  const Cloud c = iotest::full_cloud(1000);
  for (const char* name : {"a.ply", "a.xyz", "a.off", "a.pcd"}) write_cloud(c, dir.file(name));
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.off", "a.pcd", "a.ply", "a.xyz"}));
  EXPECT_EQ(read_cloud(dir.file("a.ply")).positions, c.positions);
  // Replacing an existing file: still one file, new content.
  const Cloud small = iotest::full_cloud(3, 7);
  write_cloud(small, dir.file("a.ply"));
  EXPECT_EQ(read_cloud(dir.file("a.ply")).positions, small.positions);
  EXPECT_EQ(dir.entries().size(), 4u);
}

TEST(AtomicWrite, AFailingWriterLeavesTheOldFileAndNoTemporary) {
  iotest::TempDir dir;
  const std::string path = dir.file("keep.ply");
  iotest::write_bytes(path, "old content");
  EXPECT_THROW(write_file_atomically(
                   path,
                   [](std::ostream& out) {
                     out << std::string(3 << 20, 'x');  // past the buffer: bytes hit the temp file
                     throw InputError("stop");
                   }),
               InputError);
  EXPECT_EQ(iotest::read_bytes(path), "old content");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"keep.ply"}));
  // A cloud that cannot be written (a field of the wrong size) does not touch the file.
  Cloud bad = iotest::full_cloud(10);
  bad.k1.pop_back();
  const std::string msg = iotest::input_error([&] { write_cloud(bad, path); });
  EXPECT_NE(msg.find("k1"), std::string::npos) << msg;
  EXPECT_EQ(iotest::read_bytes(path), "old content");
  // Nor does a value its type cannot hold, found halfway through.
  Cloud over = iotest::full_cloud(10);
  over.extras.push_back({"c", "uchar", std::vector<double>(10, 7.0)});
  over.extras.back().values[6] = 300;
  EXPECT_NE(iotest::input_error([&] { write_cloud(over, path); }).find("does not fit"),
            std::string::npos);
  EXPECT_EQ(iotest::read_bytes(path), "old content");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"keep.ply"}));
}

TEST(AtomicWrite, RefusesToOverwriteTheInputUnderAnyName) {
  iotest::TempDir dir;
  const std::string input = dir.file("in.ply");
  write_cloud(iotest::full_cloud(20), input);
  const std::string before = iotest::read_bytes(input);
  std::filesystem::create_hard_link(input, dir.file("hard.ply"));
  std::filesystem::create_symlink(input, dir.file("soft.ply"));
  WriteOptions o;
  o.protected_paths = {input};
  for (const std::string& out :
       {input, dir.file("hard.ply"), dir.file("soft.ply"), dir.path().string() + "/./in.ply"}) {
    const std::string msg =
        iotest::input_error([&] { write_cloud(iotest::full_cloud(5), out, o); });
    EXPECT_NE(msg.find("refusing to overwrite the input"), std::string::npos) << out << ": " << msg;
  }
  EXPECT_EQ(iotest::read_bytes(input), before);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"hard.ply", "in.ply", "soft.ply"}));
  EXPECT_TRUE(same_file(input, dir.file("hard.ply")));
  EXPECT_FALSE(same_file(input, dir.file("nothing.ply")));
  // Another file is fine.
  write_cloud(iotest::full_cloud(5), dir.file("out.ply"), o);
  EXPECT_EQ(read_cloud(dir.file("out.ply")).size(), 5u);
}

TEST(AtomicWrite, KeepsTheModeOfAReplacedFileAndRejectsBadTargets) {
  iotest::TempDir dir;
  const std::string path = dir.file("m.xyz");
  iotest::write_bytes(path, "1 2 3\n");
  ::chmod(path.c_str(), 0640);
  write_cloud(iotest::full_cloud(4), path);
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_NE(
      iotest::input_error([&] { write_cloud(iotest::full_cloud(4), dir.path().string()); }).size(),
      0u);
  EXPECT_NE(iotest::input_error([&] {
              write_cloud(iotest::full_cloud(4), dir.file("no/such/dir/x.ply"));
            }).find("cannot create a temporary file"),
            std::string::npos);
  EXPECT_NE(iotest::input_error([&] {
              write_cloud(iotest::full_cloud(4), dir.file("x.e57"));
            }).find("unknown file format"),
            std::string::npos);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"m.xyz"}));
}
