// A headless Chromium driven over its DevTools pipe (--remote-debugging-pipe: JSON messages ending in NUL, read on
// fd 3, written on fd 4): one browser per test, pages opened, script values read, screenshots taken. Console
// messages and uncaught exceptions of the pages are collected.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace herd_test {

class Browser {
 public:
  //! Starts `chromium` with its profile and log in `dir`; `extra` flags are added (e.g. --log-net-log=FILE).
  Browser(const std::string& chromium, const std::string& dir, const std::vector<std::string>& extra = {}) {
    int to[2], from[2];
    if (pipe(to) != 0 || pipe(from) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(to[0], 3);
      dup2(from[1], 4);
      const int log = ::open((dir + "/chromium.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(log, 1);
      dup2(log, 2);
      for (int fd = 5; fd < 256; ++fd) close(fd);
      std::vector<std::string> args = {chromium, "--headless", "--no-sandbox", "--disable-gpu",
                                       "--enable-unsafe-swiftshader", "--hide-scrollbars", "--no-first-run",
                                       "--disable-background-networking", "--disable-component-update",
                                       "--disable-sync", "--host-resolver-rules=MAP * ~NOTFOUND",
                                       "--enable-logging=stderr", "--v=0", "--remote-debugging-pipe",
                                       "--user-data-dir=" + dir + "/profile"};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(chromium.c_str(), argv.data());
      _exit(127);
    }
    close(to[0]);
    close(from[1]);
    out_ = to[1];
    in_ = from[0];
    const nlohmann::json target = call("Target.createTarget", {{"url", "about:blank"}}, false);
    session_ = call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}}, false)["sessionId"];
    call("Runtime.enable", nlohmann::json::object());
    call("Page.enable", nlohmann::json::object());
    call("Emulation.setDeviceMetricsOverride",
         {{"width", 1000}, {"height", 1500}, {"deviceScaleFactor", 1}, {"mobile", false}});
  }
  //! Closes the browser (its net log is complete then), killing it if it does not exit within 10 s.
  ~Browser() {
    if (pid_ > 0) {
      try {
        call("Browser.close", nlohmann::json::object(), false);
      } catch (const std::exception&) {
      }
      int status = 0;
      for (int i = 0; i < 100 && waitpid(pid_, &status, WNOHANG) == 0; ++i) usleep(100000);
      if (waitpid(pid_, &status, WNOHANG) == 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
      }
    }
    if (in_ >= 0) close(in_);
    if (out_ >= 0) close(out_);
  }
  Browser(const Browser&) = delete;
  Browser& operator=(const Browser&) = delete;

  //! Loads `url` afresh (through about:blank, so a new #t= is a first load) and waits for its load event.
  void open(const std::string& url) {
    for (const std::string& u : {std::string("about:blank"), url}) {
      const int before = loads_;
      call("Page.navigate", {{"url", u}});
      while (loads_ == before) handle(nlohmann::json::parse(read_message()));
    }
  }
  //! The value of a script expression (promises awaited), as JSON.
  nlohmann::json eval(const std::string& expression) {
    const nlohmann::json r =
        call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (r.contains("exceptionDetails")) throw std::runtime_error("script failed: " + r["exceptionDetails"].dump());
    return r["result"].value("value", nlohmann::json());
  }
  //! A PNG of the viewport (1000 x 1500 px).
  std::string screenshot() { return base64_decode(call("Page.captureScreenshot", {{"format", "png"}})["data"]); }
  //! Console messages and uncaught exceptions of the pages so far, one a line.
  const std::string& console() const { return console_; }

 private:
  nlohmann::json call(const std::string& method, const nlohmann::json& params, bool in_session = true) {
    const int id = ++id_;
    nlohmann::json m = {{"id", id}, {"method", method}, {"params", params}};
    if (in_session) m["sessionId"] = session_;
    const std::string text = m.dump() + std::string(1, '\0');
    for (std::size_t done = 0; done < text.size();) {
      const ssize_t n = write(out_, text.data() + done, text.size() - done);
      if (n <= 0) throw std::runtime_error("chromium went away");
      done += static_cast<std::size_t>(n);
    }
    for (;;) {
      const nlohmann::json r = nlohmann::json::parse(read_message());
      if (r.value("id", 0) == id) {
        if (r.contains("error")) throw std::runtime_error(method + ": " + r["error"].dump());
        return r["result"];
      }
      handle(r);
    }
  }
  //! An event: counted (page loads) or collected (console, exceptions).
  void handle(const nlohmann::json& r) {
    const std::string ev = r.value("method", "");
    if (ev == "Page.loadEventFired") ++loads_;
    if (ev == "Runtime.consoleAPICalled") console_ += "console: " + r["params"]["args"].dump() + "\n";
    if (ev == "Runtime.exceptionThrown") console_ += "exception: " + r["params"]["exceptionDetails"].dump() + "\n";
  }
  std::string read_message() {
    for (;;) {
      const auto nul = buffer_.find('\0');
      if (nul != std::string::npos) {
        std::string m = buffer_.substr(0, nul);
        buffer_.erase(0, nul + 1);
        return m;
      }
      char chunk[65536];
      const ssize_t n = read(in_, chunk, sizeof chunk);
      if (n <= 0) throw std::runtime_error("chromium closed its pipe");
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  static std::string base64_decode(const std::string& s) {
    std::string out;
    unsigned v = 0;
    int bits = 0;
    for (char c : s) {
      const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
      const char* p = std::char_traits<char>::find(k, 64, c);
      if (!p) continue;  // '=' padding
      v = (v << 6) | static_cast<unsigned>(p - k);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out.push_back(static_cast<char>((v >> bits) & 0xff));
      }
    }
    return out;
  }

  pid_t pid_{-1};
  int in_{-1}, out_{-1};
  int id_{0};
  int loads_{0};
  std::string session_, buffer_, console_;
};

}  // namespace herd_test
