#include "ffrig/rig/bound_filter.hpp"

#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace ffrig::rig {
namespace {

// A UDP socket filter sees the datagram from its UDP header: the LCM header starts at 8
// (bound_filter_test.cpp checks it against the kernel).
constexpr std::uint32_t kUdp = 8;
constexpr std::uint32_t kMagicShort = 0x4c433032;  // "LC02"
constexpr std::uint32_t kMagicLong = 0x4c433033;   // "LC03"
constexpr std::uint32_t kShortName = kUdp + 8;     // magic, seqno
constexpr std::uint32_t kLongSize = kUdp + 8;      // magic, seqno, then msg_size
constexpr std::uint32_t kLongFragmentNo = kUdp + 16;
constexpr std::uint32_t kLongName = kUdp + 20;
constexpr std::uint32_t kAccept = 0xffffffffu;  // keep the whole datagram
constexpr std::uint32_t kDrop = 0;
constexpr std::size_t kMaxChannelName = 63;  // LCM_MAX_CHANNEL_NAME_LENGTH

// A program under construction; conditional jumps go forward to labels resolved at the end
// (classic BPF has 8-bit forward offsets only, so every jump here stays within one block).
class Program {
 public:
  using Label = std::size_t;
  Label label() {
    at_.push_back(kUnplaced);
    return at_.size() - 1;
  }
  void place(Label l) { at_[l] = code_.size(); }
  void op(std::uint16_t code, std::uint32_t k) { code_.push_back(BPF_STMT(code, k)); }
  void ret(std::uint32_t k) { op(BPF_RET | BPF_K, k); }
  void load_word(std::uint32_t at) { op(BPF_LD | BPF_W | BPF_ABS, at); }
  void load_len() { op(BPF_LD | BPF_W | BPF_LEN, 0); }
  /// if (A <cmp> k) goto yes else goto no; a label of kNext falls through.
  void jump(std::uint16_t cmp, std::uint32_t k, Label yes, Label no) {
    fixups_.push_back({code_.size(), yes, no});
    code_.push_back(BPF_JUMP(BPF_JMP | cmp | BPF_K, k, 0, 0));
  }
  void always(Label to) {
    fixups_.push_back({code_.size(), to, kNext, true});
    code_.push_back(BPF_JUMP(BPF_JMP | BPF_JA, 0, 0, 0));
  }
  std::vector<sock_filter> finish() {
    for (const Fixup& f : fixups_) {
      const auto offset = [&](Label l) -> std::size_t {
        if (l == kNext) return 0;
        if (at_[l] == kUnplaced || at_[l] <= f.at) throw std::invalid_argument("bad BPF label");
        return at_[l] - f.at - 1;
      };
      if (f.always) {
        code_[f.at].k = static_cast<std::uint32_t>(offset(f.yes));
        continue;
      }
      const std::size_t yes = offset(f.yes), no = offset(f.no);
      if (yes > 255 || no > 255) throw std::invalid_argument("BPF jump too far");
      code_[f.at].jt = static_cast<std::uint8_t>(yes);
      code_[f.at].jf = static_cast<std::uint8_t>(no);
    }
    if (code_.size() > BPF_MAXINSNS) throw std::invalid_argument("BPF program too long");
    return code_;
  }
  static constexpr Label kNext = static_cast<Label>(-1);

 private:
  static constexpr std::size_t kUnplaced = static_cast<std::size_t>(-1);
  struct Fixup {
    std::size_t at;
    Label yes, no;
    bool always = false;
  };
  std::vector<sock_filter> code_;
  std::vector<std::size_t> at_;
  std::vector<Fixup> fixups_;
};

// Goes to `mismatch` unless the datagram holds `name` and its NUL at `at`. The last word's
// bytes after the NUL are the payload's: masked off.
void match_name(Program& p, const std::string& name, std::uint32_t at, Program::Label mismatch) {
  const std::size_t n = name.size() + 1;  // with its NUL
  const std::size_t words = (n + 3) / 4;
  p.load_len();
  p.jump(BPF_JGE, at + static_cast<std::uint32_t>(4 * words), Program::kNext, mismatch);
  for (std::size_t w = 0; w < words; ++w) {
    std::uint32_t v = 0, mask = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const std::size_t c = 4 * w + i;
      v <<= 8;
      mask <<= 8;
      if (c < n) {
        v |= c < name.size() ? static_cast<unsigned char>(name[c]) : 0u;
        mask |= 0xff;
      }
    }
    p.load_word(at + static_cast<std::uint32_t>(4 * w));
    if (mask != 0xffffffffu) p.op(BPF_ALU | BPF_AND | BPF_K, mask);
    p.jump(BPF_JEQ, v, Program::kNext, mismatch);
  }
}

// if (A > limit) drop else accept.
void drop_above(Program& p, std::uint32_t limit) {
  Program::Label drop = p.label(), accept = p.label();
  p.jump(BPF_JGT, limit, drop, accept);
  p.place(drop);
  p.ret(kDrop);
  p.place(accept);
  p.ret(kAccept);
}

}  // namespace

std::vector<sock_filter> bound_filter_program(const std::vector<DatagramBound>& channels) {
  std::uint32_t largest = 0;
  for (const DatagramBound& c : channels) {
    if (c.channel.empty() || c.channel.size() > kMaxChannelName)
      throw std::invalid_argument("bound filter: bad channel name '" + c.channel + "'");
    largest = std::max(largest, c.max_bytes);
  }
  Program p;
  const Program::Label is_long = p.label(), short_message = p.label(), not_long = p.label(),
                       not_short = p.label(), later_fragment = p.label();
  // Too short for an LCM header: LCM drops it itself.
  p.load_len();
  p.jump(BPF_JGE, kUdp + 8, Program::kNext, not_short);
  p.load_word(kUdp);
  p.jump(BPF_JEQ, kMagicLong, Program::kNext, not_long);
  p.always(is_long);
  p.place(not_long);
  p.jump(BPF_JEQ, kMagicShort, Program::kNext, not_short);
  p.always(short_message);
  p.place(not_short);
  p.ret(kAccept);

  // LC03: msg_size into M[0]; a datagram too short for the fragment header makes the load fail,
  // which drops it (LCM would read its header fields past the end).
  p.place(is_long);
  p.load_word(kLongSize);
  p.op(BPF_ST, 0);
  p.op(BPF_LD | BPF_H | BPF_ABS, kLongFragmentNo);
  const Program::Label first_fragment = p.label();
  p.jump(BPF_JEQ, 0, first_fragment, Program::kNext);
  p.always(later_fragment);  // past every channel's block: further than a conditional jump goes
  p.place(first_fragment);
  for (const DatagramBound& c : channels) {
    const Program::Label next = p.label();
    match_name(p, c.channel, kLongName, next);
    p.op(BPF_LD | BPF_MEM, 0);
    drop_above(p, c.max_bytes);
    p.place(next);
  }
  p.place(later_fragment);  // and fragment 0 of another channel
  p.op(BPF_LD | BPF_MEM, 0);
  drop_above(p, largest);

  // LC02: the payload is what follows the channel's NUL.
  p.place(short_message);
  for (const DatagramBound& c : channels) {
    const Program::Label next = p.label();
    match_name(p, c.channel, kShortName, next);
    p.load_len();
    drop_above(p, kShortName + static_cast<std::uint32_t>(c.channel.size()) + 1 + c.max_bytes);
    p.place(next);
  }
  p.ret(kAccept);  // another channel: at most one datagram (64 kB), in LCM's ring buffer
  return p.finish();
}

std::string attach_bound_filter(int fd, const std::vector<sock_filter>& program) {
  sock_fprog prog{static_cast<unsigned short>(program.size()),
                  const_cast<sock_filter*>(program.data())};
  if (setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &prog, sizeof prog) != 0)
    return std::string("SO_ATTACH_FILTER: ") + std::strerror(errno);
  return "";
}

std::vector<int> udp_sockets_on_port(int port) {
  std::vector<int> fds;
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return fds;
  while (const dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    struct stat st {};
    if (fstat(static_cast<int>(fd), &st) != 0 || !S_ISSOCK(st.st_mode)) continue;
    int type = 0;
    socklen_t len = sizeof type;
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_TYPE, &type, &len) != 0 ||
        type != SOCK_DGRAM)
      continue;
    sockaddr_in addr{};
    len = sizeof addr;
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&addr), &len) != 0 ||
        addr.sin_family != AF_INET || ntohs(addr.sin_port) != port)
      continue;
    fds.push_back(static_cast<int>(fd));
  }
  closedir(dir);
  return fds;
}

}  // namespace ffrig::rig
