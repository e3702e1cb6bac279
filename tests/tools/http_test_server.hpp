// A minimal HTTP/1.1 server on 127.0.0.1 (an ephemeral port) for the fetch tests: one thread,
// one request per connection, answers from a handler. Besides normal replies it can hang (accept
// and never answer: a timeout) or truncate (promise more bytes than it sends, then close).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace lazo::test {

class HttpTestServer {
 public:
  enum class Mode { kNormal, kHang, kTruncate };
  struct Reply {
    int status = 200;
    std::string body;
    std::vector<std::string> headers;  // "Name: value"
    Mode mode = Mode::kNormal;
  };
  struct Request {
    std::string target;  // "/gp.php?GROUP=..."
    std::string head;    // the whole request head
    [[nodiscard]] std::string header(const std::string& name) const {
      std::string lower_head = head, key = "\r\n" + name + ":";
      for (auto& c : lower_head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const auto p = lower_head.find(key);
      if (p == std::string::npos) return {};
      auto b = p + key.size();
      while (b < head.size() && head[b] == ' ') ++b;
      const auto e = head.find("\r\n", b);
      return head.substr(b, e - b);
    }
  };
  using Handler = std::function<Reply(const Request&)>;

  explicit HttpTestServer(Handler h) : handler_(std::move(h)) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error("socket");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 16) != 0)
      throw std::runtime_error("bind/listen");
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { loop(); });
  }
  ~HttpTestServer() {
    stop_ = true;
    thread_.join();
    for (int c : hung_) ::close(c);
    ::close(fd_);
  }
  HttpTestServer(const HttpTestServer&) = delete;
  HttpTestServer& operator=(const HttpTestServer&) = delete;

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::string base_url() const {
    return "http://127.0.0.1:" + std::to_string(port_) + "/gp.php";
  }
  [[nodiscard]] std::vector<Request> requests() const {
    std::lock_guard<std::mutex> l(mu_);
    return requests_;
  }

 private:
  void loop() {
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int c = ::accept(fd_, nullptr, nullptr);
      if (c < 0) continue;
      std::string head;
      char buf[4096];
      while (head.find("\r\n\r\n") == std::string::npos) {
        pollfd q{c, POLLIN, 0};
        if (::poll(&q, 1, 2000) <= 0) break;
        const ssize_t n = ::recv(c, buf, sizeof buf, 0);
        if (n <= 0) break;
        head.append(buf, static_cast<std::size_t>(n));
      }
      Request rq;
      rq.head = head;
      const auto sp1 = head.find(' '), sp2 = head.find(' ', sp1 + 1);
      if (sp1 != std::string::npos && sp2 != std::string::npos)
        rq.target = head.substr(sp1 + 1, sp2 - sp1 - 1);
      {
        std::lock_guard<std::mutex> l(mu_);
        requests_.push_back(rq);
      }
      const Reply r = handler_(rq);
      if (r.mode == Mode::kHang) {
        hung_.push_back(c);
        continue;
      }
      const std::size_t promised = r.mode == Mode::kTruncate ? r.body.size() * 2 + 100
                                                             : r.body.size();
      std::string out = "HTTP/1.1 " + std::to_string(r.status) + " " + reason(r.status) + "\r\n";
      out += "Content-Length: " + std::to_string(promised) + "\r\nConnection: close\r\n";
      for (const auto& h : r.headers) out += h + "\r\n";
      out += "\r\n";
      if (r.status != 304) out += r.body;
      std::size_t off = 0;
      while (off < out.size()) {
        const ssize_t n = ::send(c, out.data() + off, out.size() - off, MSG_NOSIGNAL);
        if (n <= 0) break;
        off += static_cast<std::size_t>(n);
      }
      ::close(c);
    }
  }
  static const char* reason(int s) {
    switch (s) {
      case 200: return "OK";
      case 304: return "Not Modified";
      case 404: return "Not Found";
      case 500: return "Internal Server Error";
      default: return "Status";
    }
  }

  Handler handler_;
  int fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mu_;
  std::vector<Request> requests_;
  std::vector<int> hung_;
};

}  // namespace lazo::test
