// The virtual board. See virtual_board.hpp.
#include "virtual_board.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "lazo/link/nmea.hpp"

namespace lazo::vboard {

namespace {
[[noreturn]] void sys_fail(const std::string& what) {
  throw std::runtime_error(what + ": " + std::strerror(errno));
}
void set_nonblock(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

// A raw pty: the master (non-blocking) and our own slave descriptor, so that the master never
// sees a hang-up when a program closes its end. Returns the slave path.
std::string make_pty(int* master, int* slave) {
  *master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (*master < 0 || ::grantpt(*master) != 0 || ::unlockpt(*master) != 0) sys_fail("posix_openpt");
  const char* name = ::ptsname(*master);
  if (name == nullptr) sys_fail("ptsname");
  const std::string path = name;
  *slave = ::open(path.c_str(), O_RDWR | O_NOCTTY);
  if (*slave < 0) sys_fail(path);
  termios t{};
  ::tcgetattr(*slave, &t);
  ::cfmakeraw(&t);
  ::cfsetispeed(&t, B9600);
  ::cfsetospeed(&t, B9600);
  ::tcsetattr(*slave, TCSANOW, &t);
  set_nonblock(*master);
  return path;
}

// The second an NMEA line belongs to: its time of day (RMC, GGA; -1: none) and, from an RMC
// with a date, the whole UTC second (-1: unknown).
void nmea_line_time(const std::string& line, std::int64_t* tod_s, std::int64_t* utc_s) {
  *tod_s = -1;
  *utc_s = -1;
  const std::size_t star = line.rfind('*');
  if (line.empty() || line[0] != '$' || star == std::string::npos) return;
  const char* b = line.data() + 1;
  const std::size_t n = star - 1;
  const auto a = nmea::parse_address(b, n);
  if (!a) return;
  if (a->type == nmea::SentenceType::kRmc) {
    const auto r = nmea::parse_rmc(b, n);
    if (!r || !r->has_time_of_day) return;
    *tod_s = r->time_of_day_us / kMicrosPerSecond;
    if (r->has_time) *utc_s = r->utc.utc_us / kMicrosPerSecond;
  } else if (a->type == nmea::SentenceType::kGga) {
    const auto g = nmea::parse_gga(b, n);
    if (g && g->has_time_of_day) *tod_s = g->time_of_day_us / kMicrosPerSecond;
  }
}
}  // namespace

VirtualBoard::VirtualBoard(const VirtualBoardOptions& o) : opt_(o), mem_(o.eeprom_bytes, 0xFF) {
  if (opt_.eeprom_page == 0 || (opt_.eeprom_page & (opt_.eeprom_page - 1)) != 0)
    throw std::runtime_error("EEPROM page size must be a power of two");
  if (opt_.eeprom_initial.size() == mem_.size()) mem_ = opt_.eeprom_initial;
  if (!opt_.eeprom_file.empty()) {
    eeprom_fd_ = ::open(opt_.eeprom_file.c_str(), O_RDWR | O_CREAT, 0644);
    if (eeprom_fd_ < 0) sys_fail(opt_.eeprom_file);
    const ssize_t got = ::pread(eeprom_fd_, mem_.data(), mem_.size(), 0);
    if (got < 0) sys_fail(opt_.eeprom_file);
    if (static_cast<std::size_t>(got) < mem_.size()) {  // new or short file: erased (0xFF)
      std::fill(mem_.begin() + got, mem_.end(), 0xFF);
      if (::pwrite(eeprom_fd_, mem_.data(), mem_.size(), 0) != static_cast<ssize_t>(mem_.size()))
        sys_fail(opt_.eeprom_file);
    }
  }
  rtc_valid_ = opt_.rtc_valid;
  rtc_at_zero_us_ = opt_.rtc_start.utc_us;
  motor_pos_[0] = opt_.az_start_steps;
  motor_pos_[1] = opt_.el_above_switch_steps;
  if (!opt_.step_log.empty()) {
    step_log_ = std::fopen(opt_.step_log.c_str(), "w");
    if (step_log_ == nullptr) sys_fail(opt_.step_log);
    std::fprintf(step_log_, "# lazo-board step log: utc_us axis dir (motor direction)\n");
  }
  real_ref_ = std::chrono::steady_clock::now();
  // GPS replay: consecutive lines of the same time of day are one second
  std::int64_t group_tod = -1;  // the time of day of the current group (-1: none yet)
  for (const std::string& raw : opt_.gps_lines) {
    std::string line = raw;
    while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
    if (line.empty()) continue;
    std::int64_t tod = -1, utc = -1;
    nmea_line_time(line, &tod, &utc);
    if (gps_groups_.empty() || (tod >= 0 && group_tod >= 0 && tod != group_tod)) {
      gps_groups_.push_back(GpsGroup{std::string(), -1});
      group_tod = -1;
    }
    if (tod >= 0) group_tod = tod;
    if (utc >= 0 && gps_groups_.back().utc_us < 0)
      gps_groups_.back().utc_us = utc * kMicrosPerSecond;
    gps_groups_.back().bytes += line + "\r\n";
  }
  for (std::size_t k = 1; k < gps_groups_.size();
       ++k)  // a second without an RMC date: the one before + 1 s
    if (gps_groups_[k].utc_us < 0 && gps_groups_[k - 1].utc_us >= 0)
      gps_groups_[k].utc_us = gps_groups_[k - 1].utc_us + kMicrosPerSecond;
  if (opt_.gps_pty) gps_pty_path_ = make_pty(&gps_master_, &gps_slave_);
  gps_on_ = !gps_groups_.empty() || opt_.gps_pty;
  if (!opt_.gps_log.empty()) {
    gps_log_ = std::fopen(opt_.gps_log.c_str(), "w");
    if (gps_log_ == nullptr) sys_fail(opt_.gps_log);
    std::fprintf(gps_log_,
                 "# lazo-board PPS log: pps k board_us gps_utc_us rtc_utc_us (RTC at the edge, "
                 "before the app)\n");
  }
}

VirtualBoard::~VirtualBoard() {
  if (step_log_ != nullptr) std::fclose(step_log_);
  if (gps_log_ != nullptr) std::fclose(gps_log_);
  for (int fd :
       {eeprom_fd_, pty_master_, pty_slave_, listen_fd_, client_fd_, gps_master_, gps_slave_})
    if (fd >= 0) ::close(fd);
}

std::string VirtualBoard::open_pty() {
  // Keep a slave descriptor open ourselves: the master then never sees EIO/hang-up when the
  // host closes the port, and a new host can open it again.
  const std::string path = make_pty(&pty_master_, &pty_slave_);
  termios t{};
  ::tcgetattr(pty_slave_, &t);
  ::cfsetispeed(&t, B115200);
  ::cfsetospeed(&t, B115200);
  ::tcsetattr(pty_slave_, TCSANOW, &t);
  return path;
}

void VirtualBoard::listen_tcp(int port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listen_fd_ < 0) sys_fail("socket");
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) sys_fail("bind");
  if (::listen(listen_fd_, 1) != 0) sys_fail("listen");
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  tcp_port_ = ntohs(a.sin_port);
  set_nonblock(listen_fd_);
}

void VirtualBoard::accept_client() {
  // The newest connection wins (like a serial port opened by a new program): a host that went
  // away without the board noticing never blocks the next one.
  if (listen_fd_ < 0) return;
  const int fd = ::accept(listen_fd_, nullptr, nullptr);
  if (fd < 0) return;
  set_nonblock(fd);
  drop_client();
  client_fd_ = fd;
}

void VirtualBoard::drop_client() {
  if (client_fd_ >= 0) ::close(client_fd_);
  client_fd_ = -1;
}

std::size_t VirtualBoard::serial_read(std::uint8_t* buf, std::size_t cap) {
  if (!powered_ || cap == 0) return 0;
  int fd = pty_master_;
  if (listen_fd_ >= 0) {
    accept_client();
    fd = client_fd_;
  }
  if (fd < 0) {
    if (pty_master_ >= 0 || listen_fd_ >= 0) return 0;
    std::size_t n = 0;
    while (n < cap && !in_.empty()) {
      buf[n++] = in_.front();
      in_.pop_front();
    }
    return n;
  }
  const ssize_t got = ::read(fd, buf, cap);
  if (got > 0) return static_cast<std::size_t>(got);
  if (got == 0 && fd == client_fd_) drop_client();
  if (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EIO && fd == client_fd_)
    drop_client();
  return 0;
}

std::size_t VirtualBoard::serial_write(const std::uint8_t* data, std::size_t n) {
  if (!powered_) return n;
  const int fd = listen_fd_ >= 0 ? client_fd_ : pty_master_;
  if (fd < 0) {
    if (listen_fd_ >= 0) return n;  // nobody connected: the bytes are lost on the wire
    out_.insert(out_.end(), data, data + n);
    return n;
  }
  const ssize_t put = ::write(fd, data, n);
  if (put > 0) return static_cast<std::size_t>(put);
  if (put < 0 && errno != EAGAIN && errno != EWOULDBLOCK && fd == client_fd_) {
    drop_client();
    return n;
  }
  return 0;
}

std::vector<std::uint8_t> VirtualBoard::take_output() {
  std::vector<std::uint8_t> o;
  o.swap(out_);
  return o;
}

void VirtualBoard::feed_input(const std::uint8_t* data, std::size_t n) {
  in_.insert(in_.end(), data, data + n);
}

bool VirtualBoard::eeprom_read(std::uint32_t addr, std::uint8_t* buf, std::size_t n) {
  if (!powered_ || eeprom_write_busy() || addr + n > mem_.size()) return false;
  std::memcpy(buf, mem_.data() + addr, n);
  return true;
}

bool VirtualBoard::eeprom_write(std::uint32_t addr, const std::uint8_t* data, std::size_t n) {
  if (!powered_ || eeprom_write_busy() || n == 0 || addr + n > mem_.size()) return false;
  if (addr / opt_.eeprom_page != (addr + n - 1) / opt_.eeprom_page) return false;
  if (page_writes_ == opt_.fail_write_at) {  // a bus error: the device does not acknowledge
    ++page_writes_;
    return false;
  }
  std::size_t keep = n;
  if (opt_.power_cut_after_writes >= 0 && page_writes_ == opt_.power_cut_after_writes) {
    keep = n / 2;  // the cut lands in the middle of this page's write cycle
    powered_ = false;
  }
  std::memcpy(mem_.data() + addr, data, keep);
  if (eeprom_fd_ >= 0 && keep > 0 &&
      ::pwrite(eeprom_fd_, data, keep, addr) != static_cast<ssize_t>(keep))
    sys_fail(opt_.eeprom_file);
  ++page_writes_;
  write_done_us_ = now_us_ + opt_.eeprom_write_us;
  return powered_;
}

void VirtualBoard::rtc_set(Instant t) {
  rtc_at_zero_us_ = t.utc_us - now_us_;
  rtc_valid_ = true;
}

void VirtualBoard::rtc_set_alarm(Instant t) {
  alarm_us_ = t.utc_us - t.utc_us % 1'000'000 -
              (t.utc_us % 1'000'000 < 0 ? 1'000'000 : 0);  // second resolution, down
  alarm_set_ = true;
  alarm_fired_ = rtc_now().utc_us >= alarm_us_;
}

void VirtualBoard::rtc_clear_alarm() {
  alarm_set_ = false;
  alarm_fired_ = false;
}

void VirtualBoard::drivers_on(bool on) {
  drivers_ = on;
  if (!on) queue_.clear();
  if (step_log_ != nullptr)
    std::fprintf(step_log_, "# %lld drivers %s\n", static_cast<long long>(rtc_now().utc_us),
                 on ? "on" : "off");
}

bool VirtualBoard::step_push(fw::BoardStep ev) {
  if (queue_.size() >= opt_.step_queue || ev.axis > 1 || (ev.dir != 1 && ev.dir != -1))
    return false;
  if (ev.t_us < now_us_) ev.t_us = now_us_;
  if (!queue_.empty() && ev.t_us < queue_.back().t_us) ev.t_us = queue_.back().t_us;
  queue_.push_back(ev);
  if (ev.t_us <= now_us_) issue_due_steps(now_us_);
  return true;
}

void VirtualBoard::issue_due_steps(std::int64_t upto_us) {
  while (!queue_.empty() && queue_.front().t_us <= upto_us) {
    const fw::BoardStep s = queue_.front();
    queue_.pop_front();
    if (!drivers_) ++steps_off_;
    motor_pos_[s.axis] += s.dir;
    last_step_us_ = std::max(s.t_us, last_step_us_);
    if (step_log_ != nullptr)
      std::fprintf(step_log_, "%lld %d %+d\n", static_cast<long long>(rtc_at_zero_us_ + s.t_us),
                   s.axis, s.dir);
  }
}

std::int64_t VirtualBoard::gps_edge_us(std::size_t k) const {
  return opt_.gps_first_edge_us +
         std::llround(static_cast<double>(k) * 1e6 * (1.0 + opt_.gps_ppm * 1e-6));
}

std::int64_t VirtualBoard::gps_next_event_us() const {
  std::int64_t t = INT64_MAX;
  const bool more_edges = opt_.gps_pty || gps_next_edge_ < gps_groups_.size();
  if (gps_on_ && more_edges) t = gps_edge_us(gps_next_edge_);
  if (gps_next_bytes_ < gps_groups_.size())
    t = std::min(t, gps_edge_us(gps_next_bytes_) + opt_.gps_sentence_delay_us);
  return t;
}

void VirtualBoard::gps_fire(std::int64_t upto_us) {
  if (!gps_on_ || !powered_) return;
  for (;;) {
    const bool more_edges = opt_.gps_pty || gps_next_edge_ < gps_groups_.size();
    const std::int64_t te = more_edges ? gps_edge_us(gps_next_edge_) : INT64_MAX;
    const std::int64_t tb = gps_next_bytes_ < gps_groups_.size()
                                ? gps_edge_us(gps_next_bytes_) + opt_.gps_sentence_delay_us
                                : INT64_MAX;
    if (te <= upto_us && te <= tb) {
      const std::int64_t truth = gps_next_edge_ < gps_groups_.size()
                                     ? gps_groups_[gps_next_edge_].utc_us
                                     : -1;
      gps_pps_pending_ = true;
      gps_pps_us_ = te;
      gps_edges_.push_back(GpsEdge{te, truth, rtc_at_zero_us_ + te});
      if (gps_log_ != nullptr)
        std::fprintf(gps_log_, "pps %zu %lld %lld %lld\n", gps_next_edge_,
                     static_cast<long long>(te), static_cast<long long>(truth),
                     static_cast<long long>(rtc_at_zero_us_ + te));
      ++gps_next_edge_;
    } else if (tb <= upto_us) {
      const std::string& b = gps_groups_[gps_next_bytes_].bytes;
      gps_in_.insert(gps_in_.end(), b.begin(), b.end());
      ++gps_next_bytes_;
    } else {
      return;
    }
  }
}

std::size_t VirtualBoard::gps_read(std::uint8_t* buf, std::size_t cap) {
  if (!powered_ || cap == 0) return 0;
  if (gps_master_ >= 0) {
    const ssize_t got = ::read(gps_master_, buf, cap);
    if (got > 0) return static_cast<std::size_t>(got);
  }
  std::size_t n = 0;
  while (n < cap && !gps_in_.empty()) {
    buf[n++] = gps_in_.front();
    gps_in_.pop_front();
  }
  return n;
}

bool VirtualBoard::gps_pps(std::int64_t* edge_us) {
  if (!gps_pps_pending_ || !powered_) return false;
  gps_pps_pending_ = false;
  *edge_us = gps_pps_us_;
  return true;
}

void VirtualBoard::advance_to(std::int64_t t_us) {
  while (now_us_ < t_us) {
    std::int64_t next = t_us;
    if (!queue_.empty() && queue_.front().t_us < next) next = queue_.front().t_us;
    if (now_us_ < write_done_us_ && write_done_us_ < next) next = write_done_us_;
    next = std::min(next, gps_next_event_us());
    now_us_ = next < now_us_ ? now_us_ : next;
    issue_due_steps(now_us_);
    gps_fire(now_us_);
  }
  if (alarm_set_ && rtc_now().utc_us >= alarm_us_) alarm_fired_ = true;
}

void VirtualBoard::set_speed(double speed) {
  opt_.speed = speed;
  // A new pacing reference: simulated time now_us_ is due now.
  real_ref_ = std::chrono::steady_clock::now();
  sim_ref_us_ = now_us_;
}

void VirtualBoard::wait_real(std::int64_t sim_wait_us) {
  // Paced against an absolute reference: simulated time T is due at real time
  // real_ref_ + (T - sim_ref_us_) / speed. Sleep until then (or until serial input arrives);
  // a simulation that fell behind catches up without sleeping. Overheads never accumulate.
  pollfd fds[4];
  nfds_t nfds = 0;
  if (gps_master_ >= 0) fds[nfds++] = pollfd{gps_master_, POLLIN, 0};
  if (listen_fd_ >= 0) fds[nfds++] = pollfd{listen_fd_, POLLIN, 0};
  if (client_fd_ >= 0) fds[nfds++] = pollfd{client_fd_, POLLIN, 0};
  if (pty_master_ >= 0) fds[nfds++] = pollfd{pty_master_, POLLIN, 0};
  const std::int64_t target = now_us_ + sim_wait_us;
  if (opt_.speed <= 0) {
    advance_to(target);
    return;
  }
  using clock = std::chrono::steady_clock;
  const auto due = real_ref_ +
                   std::chrono::nanoseconds(static_cast<std::int64_t>(
                       static_cast<double>(target - sim_ref_us_) * 1000.0 / opt_.speed));
  const auto now = clock::now();
  if (due > now) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(due - now).count();
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    if (nfds > 0) {
      ::ppoll(fds, nfds, &ts, nullptr);
    } else {
      ::nanosleep(&ts, nullptr);
    }
  }
  const double real_us =
      std::chrono::duration<double, std::micro>(clock::now() - real_ref_).count();
  std::int64_t sim = sim_ref_us_ + static_cast<std::int64_t>(real_us * opt_.speed);
  if (sim > target) sim = target;
  if (sim < now_us_) sim = now_us_;
  advance_to(sim);
}

void VirtualBoard::idle(std::int64_t until_us) {
  if (!powered_) return;
  if (!in_.empty() || !gps_in_.empty() || gps_pps_pending_) {
    // Input is waiting: no sleep (the caller has work to do), but the clock still moves a
    // little, as a CPU's does while it loops. An app loop that waits for a time (stop_motion:
    // the queued steps to run out; the on-board planner: a page write) spun forever on a clock
    // that never moved (fuzz_board_stream: a stop mid-slew with more Easycomm bytes queued).
    if (now_us_ < until_us) advance_to(now_us_ + 1);
    return;
  }
  std::int64_t target = until_us;
  target = std::min(target, gps_next_event_us());
  if (!queue_.empty() && queue_.front().t_us < target) target = queue_.front().t_us;
  if (now_us_ < write_done_us_ && write_done_us_ < target) target = write_done_us_;
  if (alarm_set_ && !alarm_fired_) {
    const std::int64_t a = alarm_us_ - rtc_at_zero_us_;
    if (a > now_us_ && a < target) target = a;
  }
  if (target <= now_us_) {
    advance_to(now_us_);
    return;
  }
  wait_real(target - now_us_);
}

}  // namespace lazo::vboard
