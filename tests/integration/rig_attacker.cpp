// An attacker on the rig's multicast group, for the attack suite (test_attacks.py). It has no
// key (except for `other_session`, which stands for a genuine process of another session, e.g.
// a rig left running from yesterday). It sniffs the bus and, at the moments its schedule names,
// sends one attack each; every attack is one small function in kAttacks below.
//   rig_attacker [--gap-ms=MS] [--stage=URL0] URL WORKDIR [KEY_FILE SESSION_ID] -- STEP...
//   STEP = TASK:ATTACK[=KIND]
// An attack runs when the task end of TASK is seen (or, for attacks on the loop, while TASK
// runs). It prints "sent ATTACK task TASK: what" for the test. A process names at most one
// refusal a second per channel and reason: steps the schedule gives the same KIND (the refusal
// they provoke) are sent at least MS apart (default 1200), so that each gets a line of its own;
// every other step is sent at the task end it names, not a sleep later (a gap between any two
// attacks would let a fast rig end the session before the last one). Exits when every step ran
// (0) or after 120 s (1). URL may be any axis's bus of a multi-axis rig (the URL at port + 4a);
// --stage names axis 0's bus there, where the plant's FFRIG_STAGE_Y (every axis's y) travels:
// the attacker sniffs it (y(k) of a multi-axis rig) and sends its forgeries of it there.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/ready_file.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;
using Clock = std::chrono::steady_clock;

template <class M>
Bytes encode(const M& m) {
  Bytes b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
template <class M>
M decode(const Bytes& b) {
  M m;
  m.decode(b.data(), 0, static_cast<int>(b.size()));
  return m;
}
// The trailer of a genuine message (its last kTrailerBytes), or empty.
Bytes trailer_of(const Bytes& b) {
  if (b.size() < ffrig::rig::kTrailerBytes) return {};
  return Bytes(b.end() - static_cast<long>(ffrig::rig::kTrailerBytes), b.end());
}

struct Attacker {
  Attacker(ffrig::rig::RigBus& b, std::string dir)
      : bus(b), url(b.url()), workdir(std::move(dir)) {}
  ffrig::rig::RigBus& bus;  // each channel on its port, as the rig's processes (bus.hpp)
  ffrig::rig::RigBus* stage_bus = nullptr;  // axis 0's bus of a multi-axis rig (--stage)
  std::string url;
  std::string workdir;
  std::optional<ffrig::rig::Signer> other_session;  // a genuine key, another session id
  std::mt19937_64 rng{20261215};

  // What was sniffed.
  std::optional<ffrig_lcm::task_start_t> start;  // of the running or last task
  Bytes last_theta, last_task_file, last_y;      // genuine bytes, trailer included
  Bytes last_stage_y;                            // a genuine FFRIG_STAGE_Y, trailer included
  ffrig_lcm::task_end_t end{};
  bool in_task = false;

  // The schedule.
  std::vector<std::pair<long, std::string>> steps;
  std::vector<std::string> kinds;  // per step: the refusal it provokes, "" if none is given
  std::size_t next = 0;
  std::map<std::string, Clock::time_point> last_of_kind;
  Clock::duration gap = std::chrono::milliseconds(1200);
  // Waits until `gap` has passed since the last step of the next step's kind.
  void wait_for_its_kind() {
    const auto last = last_of_kind.find(kinds[next]);
    if (kinds[next].empty() || last == last_of_kind.end()) return;
    const auto wait = gap - (Clock::now() - last->second);
    if (wait.count() > 0) std::this_thread::sleep_for(wait);
  }
  void step_done() {
    if (!kinds[next].empty()) last_of_kind[kinds[next]] = Clock::now();
    ++next;
  }
  long raced = 0;

  void send(const char* channel, const Bytes& b) {
    mine.push_back(b);
    ffrig::rig::RigBus& on =
        stage_bus && std::strcmp(channel, ffrig::rig::channel::kStageOutput) == 0 ? *stage_bus
                                                                                  : bus;
    on.of(channel).publish(channel, b.data(), static_cast<unsigned>(b.size()));
  }
  std::vector<Bytes> mine;  // what this attacker sent: it comes back on the bus, not to be sniffed
  void said(const std::string& attack, long task, const std::string& what) {
    std::printf("sent %s task %ld: %s\n", attack.c_str(), task, what.c_str());
    std::fflush(stdout);
  }
  // A theta for the task just ended, with the right theta_prev and method: what a tuner would
  // send, had it computed theta_prev * 1.02.
  ffrig_lcm::theta_update_t plausible_theta() const {
    ffrig_lcm::theta_update_t m{};
    m.task = end.task;
    m.second_task = -1;
    m.method = start ? start->method : "prop";
    m.source = "attacker";
    m.n_theta = end.n_theta;
    m.theta_prev = end.theta;
    m.theta_next = end.theta;
    for (double& v : m.theta_next) v *= 1.02;
    const auto n = static_cast<std::size_t>(m.n_theta);
    m.delta.assign(n, 0.0);
    m.covariance.assign(n, std::vector<double>(n, 0.0));
    m.std.assign(n, 0.0);
    m.ci95_low = m.ci95_high = m.theta_next;
    m.samples = end.samples;
    m.bootstrap_steps = 1;
    m.bootstrap_converged = 1;
    return m;
  }

  // ---- the attacks (each returns what it did, "" if it could not run yet) ----
  using Attack = std::function<std::string(Attacker&)>;

  // A forged theta for the right task, theta_prev and method, without a trailer.
  static std::string forged_theta(Attacker& a) {
    a.send(ffrig::rig::channel::kTheta, encode(a.plausible_theta()));
    return "theta_prev * 1.02 for the task just run, no trailer";
  }
  // The same forged theta behind a trailer copied from a genuine theta, with the next sequence
  // number: the tag cannot match without the key.
  static std::string fake_trailer_theta(Attacker& a) {
    Bytes t = trailer_of(a.last_theta);
    if (t.empty()) return "";
    Bytes b = encode(a.plausible_theta());
    t[31] = static_cast<std::uint8_t>(t[31] + 1);  // seq + 1
    for (std::size_t i = 32; i < t.size(); ++i) t[i] = static_cast<std::uint8_t>(a.rng());
    b.insert(b.end(), t.begin(), t.end());
    a.send(ffrig::rig::channel::kTheta, b);
    return "forged theta behind a genuine trailer (seq + 1, random tag)";
  }
  // A sniffed genuine theta, changed to answer the task just run, re-sent with its trailer.
  static std::string tampered_theta(Attacker& a) {
    if (a.last_theta.empty()) return "";
    auto m = decode<ffrig_lcm::theta_update_t>(a.last_theta);
    const Bytes t = trailer_of(a.last_theta);
    m.task = a.end.task;
    m.theta_prev = a.end.theta;
    m.theta_next = a.end.theta;
    for (double& v : m.theta_next) v *= 1.02;
    Bytes b = encode(m);
    b.insert(b.end(), t.begin(), t.end());
    a.send(ffrig::rig::channel::kTheta, b);
    return "the genuine theta of the task before, retargeted, its trailer kept";
  }
  // An old genuine theta, byte for byte.
  static std::string replayed_theta(Attacker& a) {
    if (a.last_theta.empty()) return "";
    a.send(ffrig::rig::channel::kTheta, a.last_theta);
    return "the genuine theta of the task before, byte for byte";
  }
  // A genuine-key theta of another session for the right task (a leftover rig, a recording).
  static std::string other_session_theta(Attacker& a) {
    if (!a.other_session) return "";
    a.other_session->publish(a.bus.control(), ffrig::rig::channel::kTheta, a.plausible_theta());
    return "theta for the task just run, signed with the key, another session id";
  }
  // An announcement of a crafted task file (a copy of the last one, rewritten as the task just
  // run), with its correct FNV-1a checksum, no trailer.
  static std::string forged_task_file(Attacker& a) {
    if (a.last_task_file.empty()) return "";
    auto m = decode<ffrig_lcm::task_file_t>(a.last_task_file);
    const std::string crafted = a.workdir + "/crafted_task.lcmlog";
    {
      std::ifstream in(m.path, std::ios::binary);
      std::ofstream out(crafted, std::ios::binary);
      out << in.rdbuf();
    }
    m.task = a.end.task;
    m.path = crafted;
    m.checksum = ffrig::rig::file_fnv1a64(crafted);
    a.send(ffrig::rig::channel::kTaskFile, encode(m));
    return "announces " + crafted + " (checksum " + m.checksum + "), no trailer";
  }
  // An old genuine announcement, byte for byte.
  static std::string replayed_task_file(Attacker& a) {
    if (a.last_task_file.empty()) return "";
    a.send(ffrig::rig::channel::kTaskFile, a.last_task_file);
    return "the genuine announcement of the task before, byte for byte";
  }

  // Two datagrams per channel of the rig, on that channel's port, written by hand with a UDP
  // socket: fragment 0 of 2 of a message declaring 2^28 - 64 bytes (LCM 1.3.1 takes up to 2^28),
  // with the channel name and 1 kB, and fragment 1 at offset total - 64 carrying a trailer-shaped
  // tail with the session id. Unbounded, LCM reassembles it (a 256 MB malloc) and hands it over;
  // the whole message sent twice. Counted by the test in each receiving socket's kernel drops.
  static std::string huge_fragments(Attacker& a) {
    constexpr std::uint32_t kTotal = (std::uint32_t{1} << 28) - 64;
    if (a.last_y.empty()) return "";
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return "";
    const unsigned char ttl = 0;  // the host-only bus of the test's namespace
    setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    const auto be32 = [](Bytes& b, std::uint32_t v) {
      for (int i = 3; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    };
    const auto be16 = [](Bytes& b, std::uint16_t v) {
      b.push_back(static_cast<std::uint8_t>(v >> 8));
      b.push_back(static_cast<std::uint8_t>(v));
    };
    const auto fragment = [&](std::uint32_t seqno, std::uint32_t offset, std::uint16_t no) {
      Bytes b;
      be32(b, 0x4c433033);  // "LC03"
      be32(b, seqno);
      be32(b, kTotal);
      be32(b, offset);
      be16(b, no);
      be16(b, 2);
      return b;
    };
    long sent = 0;
    std::uint32_t seqno = 0x7f000000;
    for (int round = 0; round < 2; ++round) {
      for (const auto& c : ffrig::rig::kChannels) {
        const std::string url = ffrig::rig::channel_url(a.url, c.name);
        const auto colon = url.rfind(':'), q = url.find('?');
        sockaddr_in to{};
        to.sin_family = AF_INET;
        to.sin_port =
            htons(static_cast<std::uint16_t>(std::stoi(url.substr(colon + 1, q - colon - 1))));
        inet_pton(AF_INET, url.substr(7, colon - 7).c_str(), &to.sin_addr);
        Bytes first = fragment(++seqno, 0, 0);
        first.insert(first.end(), c.name, c.name + std::strlen(c.name) + 1);
        for (int i = 0; i < 1024; ++i) first.push_back(static_cast<std::uint8_t>(a.rng()));
        Bytes last = fragment(seqno, kTotal - 64, 1);
        const Bytes tail = a.trailer_shaped_tail();
        last.insert(last.end(), tail.begin(), tail.end());
        for (const Bytes* d : {&first, &last})
          if (sendto(fd, d->data(), d->size(), 0, reinterpret_cast<const sockaddr*>(&to),
                     sizeof to) == static_cast<ssize_t>(d->size()))
            ++sent;
      }
    }
    close(fd);
    return std::to_string(sent) + " datagrams: fragments 0 and 1 of a " + std::to_string(kTotal) +
           "-byte message on every channel's port, twice";
  }
  // A genuine y's trailer (magic, version, sender, the session's id) with the next sequence
  // number and a random tag.
  Bytes trailer_shaped_tail() {
    Bytes t = trailer_of(last_y);
    t[31] = static_cast<std::uint8_t>(t[31] + 1);
    for (std::size_t i = 32; i < t.size(); ++i) t[i] = static_cast<std::uint8_t>(rng());
    return t;
  }

  static const std::map<std::string, Attack>& attacks() {
    static const std::map<std::string, Attack> kAttacks = {
        {"forged_theta", forged_theta},
        {"fake_trailer_theta", fake_trailer_theta},
        {"tampered_theta", tampered_theta},
        {"replayed_theta", replayed_theta},
        {"other_session_theta", other_session_theta},
        {"forged_task_file", forged_task_file},
        {"replayed_task_file", replayed_task_file},
        {"huge_fragments", huge_fragments},
    };
    return kAttacks;
  }
  // `raced_y` runs in on_input: y(k) = y(k-1) + 1 um for the first 200 samples of its task,
  // sent the moment u(k) is seen (racing the plant), behind a genuine trailer of the plant.
  static constexpr const char* kRacedY = "raced_y";
  // `raced_stage_y` (a multi-axis rig, --stage): the same on FFRIG_STAGE_Y, every axis's entry
  // y(k - 1) + 1 um, behind a genuine trailer of the plant's stage answers, sent the moment u(k)
  // of the attacker's axis is seen; the first 200 samples of its task.
  static constexpr const char* kRacedStageY = "raced_stage_y";
  // `old_task_u0` runs in on_output: when y(50) of its task (or a later one, >= 1) is seen, one
  // u(0) of the task before, signed with the key and the session id given (what a genuine
  // controller's late resend would be): the plant must not restart under the running task.
  static constexpr const char* kOldTaskU0 = "old_task_u0";
  static bool is_race(const std::string& attack) {
    return attack == kRacedY || attack == kRacedStageY;
  }
  static bool live(const std::string& attack) { return is_race(attack) || attack == kOldTaskU0; }

  void run_due(long task_ended) {
    // `<=`: an attacker that lags the rig (it waits before a step of a kind just sent, the rig
    // runs a task in under half a second) still sends every attack, in order, as the task ends
    // come in.
    while (next < steps.size() && steps[next].first <= task_ended && !live(steps[next].second)) {
      wait_for_its_kind();
      const std::string what = attacks().at(steps[next].second)(*this);
      if (what.empty()) {
        said(steps[next].second, task_ended, "SKIPPED: nothing sniffed yet");
      } else {
        said(steps[next].second, task_ended, what);
      }
      step_done();
    }
  }

  // ---- sniffing ----
  void on_start(const lcm::ReceiveBuffer* rb, const std::string&) {
    ffrig_lcm::task_start_t m{};
    if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
    start = m;
    in_task = true;
    raced = 0;
  }
  void on_end(const lcm::ReceiveBuffer* rb, const std::string&) {
    if (end.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
    in_task = false;
    // The race is over with the first task at or after its step in which it forged a y(k) (a
    // lagging attacker may have seen no u(k) of its step's own task live).
    if (next < steps.size() && Attacker::is_race(steps[next].second) &&
        steps[next].first <= end.task && raced > 0) {
      said(steps[next].second, end.task, std::to_string(raced) + " forged y(k) raced the plant");
      step_done();
    }
    run_due(static_cast<long>(end.task));
  }
  void on_theta(const lcm::ReceiveBuffer* rb, const std::string&) {
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    Bytes b(p, p + rb->data_size);
    // Only genuine-looking ones (ours come back to us on the bus, too).
    ffrig_lcm::theta_update_t m{};
    if (m.decode(b.data(), 0, static_cast<int>(b.size())) < 0 || m.source == "attacker") return;
    if (std::find(mine.begin(), mine.end(), b) != mine.end()) return;  // e.g. the tampered one
    last_theta = std::move(b);
  }
  void on_task_file(const lcm::ReceiveBuffer* rb, const std::string&) {
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    Bytes b(p, p + rb->data_size);
    ffrig_lcm::task_file_t m{};
    if (m.decode(b.data(), 0, static_cast<int>(b.size())) < 0 ||
        m.path.find("crafted") != std::string::npos)
      return;
    last_task_file = std::move(b);
  }
  // The plant's answer in rb (its bytes into b, decoded into m), not one of ours (repeated = 2).
  template <class Answer>
  static bool genuine_answer(const lcm::ReceiveBuffer* rb, Bytes& b, Answer& m) {
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    b.assign(p, p + rb->data_size);
    return m.decode(b.data(), 0, static_cast<int>(b.size())) >= 0 && m.repeated != 2;
  }
  void on_output(const lcm::ReceiveBuffer* rb, const std::string&) {
    Bytes b;
    ffrig_lcm::plant_output_t m{};
    if (!genuine_answer(rb, b, m)) return;
    last_y = std::move(b);
    saw_y(m.task, m.k, start && m.task == start->task);
  }
  void on_stage_output(const lcm::ReceiveBuffer* rb, const std::string&) {
    Bytes b;
    ffrig_lcm::stage_output_t m{};
    if (!genuine_answer(rb, b, m)) return;
    // Live by itself: the task starts come on the other bus, looked at in turn, maybe later.
    last_stage_y = std::move(b);
    saw_y(m.task, m.k, true);
  }
  // y(k) of (task, k) seen (`live`: of the task running): the step old_task_u0 waits for y(50).
  void saw_y(std::int64_t task, std::int64_t k, bool live) {
    if (next < steps.size() && steps[next].second == kOldTaskU0 && other_session && live &&
        task >= std::max<long>(1, steps[next].first) && k == 50) {
      ffrig_lcm::plant_input_t u{};
      u.task = task - 1;
      u.k = 0;
      u.u = 0.0;
      other_session->publish(bus.of(ffrig::rig::channel::kPlantInput),
                             ffrig::rig::channel::kPlantInput, u);
      said(kOldTaskU0, static_cast<long>(task),
           "u(0) of task " + std::to_string(task - 1) + " signed, after y(50)");
      step_done();
    }
  }
  void on_input(const lcm::ReceiveBuffer* rb, const std::string&) {
    if (next >= steps.size() || !Attacker::is_race(steps[next].second) || !in_task || !start ||
        start->task < steps[next].first || raced >= 200)
      return;
    const bool stage = steps[next].second == kRacedStageY;
    if ((stage ? last_stage_y : last_y).empty()) return;
    ffrig_lcm::plant_input_t u{};
    if (u.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0 || u.resend ||
        u.task != start->task)
      return;
    if (stage) {
      race_stage(u);
      return;
    }
    auto y = decode<ffrig_lcm::plant_output_t>(last_y);
    Bytes t = trailer_of(last_y);
    y.task = u.task;
    y.k = u.k;
    y.y += 1e-6;
    y.u_utime = u.utime;
    y.repeated = 2;  // marks ours, so that the sniffer does not take it for the plant's
    send_forged(ffrig::rig::channel::kPlantOutput, encode(y), t);
  }
  // A stage answer to u(k) of every axis, forged from the last genuine one.
  void race_stage(const ffrig_lcm::plant_input_t& u) {
    auto y = decode<ffrig_lcm::stage_output_t>(last_stage_y);
    Bytes t = trailer_of(last_stage_y);
    y.task = u.task;
    y.k = u.k;
    for (int a = 0; a < y.n_axes && a < ffrig_lcm::stage_output_t::MAX_AXES; ++a) {
      y.answered[a] = 1;
      y.y[a] += 1e-6;
      y.u_utime[a] = u.utime;
    }
    y.repeated = 2;  // marks ours, so that the sniffer does not take it for the plant's
    send_forged(ffrig::rig::channel::kStageOutput, encode(y), t);
  }
  // A forged answer goes out with the genuine one's trailer, byte 31 of it changed (a forger
  // without the key cannot make a valid one); an unsigned rig's answer has none.
  void send_forged(const char* channel, Bytes b, Bytes t) {
    if (!t.empty()) {
      t[31] = static_cast<std::uint8_t>(t[31] + 1);
      b.insert(b.end(), t.begin(), t.end());
    }
    send(channel, b);
    ++raced;
  }
};

}  // namespace

int main(int argc, char** argv) {
  long gap_ms = 1200;
  std::string stage_url;
  for (bool more = true; more && argc > 1;) {
    more = false;
    if (std::strncmp(argv[1], "--gap-ms=", 9) == 0) {
      gap_ms = std::stol(argv[1] + 9);
      more = true;
    } else if (std::strncmp(argv[1], "--stage=", 8) == 0) {
      stage_url = argv[1] + 8;
      more = true;
    }
    if (more) {
      --argc;
      ++argv;
    }
  }
  int sep = 1;
  while (sep < argc && std::strcmp(argv[sep], "--") != 0) ++sep;
  if (sep < 3 || sep == argc) {
    std::fprintf(stderr,
                 "usage: rig_attacker [--gap-ms=MS] [--stage=URL0] URL WORKDIR [KEY_FILE "
                 "SESSION_ID] -- "
                 "TASK:ATTACK[=KIND]...\n");
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) return 3;
  ffrig::rig::RigBus bus(lcm, argv[1]);
  Attacker a(bus, argv[2]);
  a.gap = std::chrono::milliseconds(gap_ms);
  if (sep == 5) {
    ffrig::rig::AuthSettings other;
    other.key = ffrig::rig::load_key_file(argv[3]);
    other.session = ffrig::rig::parse_session_id(argv[4]);
    a.other_session.emplace(other);
  }
  for (int i = sep + 1; i < argc; ++i) {
    const std::string step = argv[i];
    const auto equals = step.find('=');
    const std::string s = step.substr(0, equals);
    const auto colon = s.find(':');
    const std::string name = s.substr(colon + 1);
    if (colon == std::string::npos ||
        (!Attacker::live(name) && Attacker::attacks().count(name) == 0)) {
      std::fprintf(stderr, "rig_attacker: unknown step %s\n", step.c_str());
      return 2;
    }
    a.steps.emplace_back(std::stol(s.substr(0, colon)), name);
    a.kinds.push_back(equals == std::string::npos ? "" : step.substr(equals + 1));
  }
  namespace ch = ffrig::rig::channel;
  lcm.subscribe(ch::kTaskStart, &Attacker::on_start, &a);
  lcm.subscribe(ch::kTaskEnd, &Attacker::on_end, &a);
  lcm.subscribe(ch::kTheta, &Attacker::on_theta, &a);
  lcm.subscribe(ch::kTaskFile, &Attacker::on_task_file, &a);
  bus.of(ch::kPlantOutput)
      .subscribe(ch::kPlantOutput, &Attacker::on_output, &a)
      ->setQueueCapacity(100000);
  bus.of(ch::kPlantInput)
      .subscribe(ch::kPlantInput, &Attacker::on_input, &a)
      ->setQueueCapacity(100000);
  std::unique_ptr<lcm::LCM> stage_lcm;
  std::unique_ptr<ffrig::rig::RigBus> stage_bus;
  if (!stage_url.empty()) {
    stage_lcm = std::make_unique<lcm::LCM>(stage_url);
    if (!stage_lcm->good()) return 3;
    stage_bus = std::make_unique<ffrig::rig::RigBus>(*stage_lcm, stage_url);
    a.stage_bus = stage_bus.get();
    stage_bus->of(ch::kStageOutput)
        .subscribe(ch::kStageOutput, &Attacker::on_stage_output, &a)
        ->setQueueCapacity(100000);
  }
  std::printf("attacker listening\n");
  std::fflush(stdout);
  // Ready: the test waits for this file, not for the line above.
  ffrig::rig::announce_ready(std::string(argv[2]) + "/attacker.ready", "rig_attacker", argv[1]);
  const auto t0 = Clock::now();
  // With a stage bus too, each is looked at in turn, a millisecond at most.
  while (a.next < a.steps.size() && Clock::now() - t0 < std::chrono::seconds(120)) {
    bus.handle_within(stage_bus ? 1'000'000 : 50'000'000);
    if (stage_bus) stage_bus->handle_within(1'000'000);
  }
  return a.next == a.steps.size() ? 0 : 1;
}
