#include "vibroheap/dem/thread_team.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vibroheap::dem {

namespace {

std::string fixed(double x, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, x);
  return text;
}

}  // namespace

ThreadTeam::ThreadTeam(int most, bool adapt, std::size_t grains, double idle_cores)
    : most_(std::max(1, most)), adapt_(adapt), cost_(static_cast<std::size_t>(std::max(1, most)), 0.0),
      particle_steps_(cost_.size(), 0.0) {
  cap_ = most_;
  if (adapt_) {
    cap_ = static_cast<int>(std::clamp<std::size_t>(grains / kGrainsPerThread, 1, static_cast<std::size_t>(most_)));
    if (cap_ < most_)
      note_ = std::to_string(grains) + " grains give each of " + std::to_string(most_) + " threads too little work";
  }
  current_ = cap_;
  if (adapt_ && cap_ > 1) {
    const double idle = idle_cores >= 0 ? idle_cores : vibroheap::free_cores();
    const int start = std::clamp(static_cast<int>(std::lround(idle)), 1, cap_);
    if (start < cap_) note_ = fixed(idle, 1) + " of " + std::to_string(vibroheap::usable_cores()) + " cores idle at the start";
    current_ = start;
  }
  if (current_ == most_) note_.clear();
}

int ThreadTeam::mostly() const {
  const auto top = std::max_element(particle_steps_.begin(), particle_steps_.end());
  return *top > 0 ? static_cast<int>(top - particle_steps_.begin()) + 1 : current_;
}

void ThreadTeam::record(double seconds, std::size_t grains) {
  particle_steps_[static_cast<std::size_t>(current_ - 1)] += static_cast<double>(grains);
  window_seconds_ += seconds;
  window_particles_ += static_cast<double>(grains);
  if (warming_) {
    // The first steps after a change of team are slower (a woken thread, caches of the other
    // core, a virtual CPU the host had parked): they are not timed.
    if (window_seconds_ >= 0.5 * kWindowSeconds) warming_ = false, window_seconds_ = window_particles_ = 0;
    return;
  }
  if (window_seconds_ >= kWindowSeconds) end_window();
}

void ThreadTeam::switch_to(int team, const std::string& why) {
  if (team != current_) warming_ = true;
  current_ = team;
  note_ = team < most_ ? why : "";
}

void ThreadTeam::end_window() {
  const double cost = window_particles_ > 0 ? window_seconds_ / window_particles_ : 0;
  window_seconds_ = window_particles_ = 0;
  if (!adapt_ || cap_ == 1 || cost <= 0) return;
  double& mine = cost_[static_cast<std::size_t>(current_ - 1)];
  if (probing_ > 0) {
    // The try's window against the team it interrupted. A 10 % margin keeps the timing noise of a
    // shared virtual machine from swapping teams back and forth.
    mine = cost;
    const double held = cost_[static_cast<std::size_t>(previous_ - 1)];
    if (cost < 0.9 * held) {
      switch_to(probing_, probing_ < previous_ ? std::to_string(previous_) + " threads ran " + fixed(cost / held, 2) +
                                                     "x as fast as " + std::to_string(probing_) +
                                                     " (a core busy with another process, or too few grains)"
                                               : note_);
      interval_ = 8;
    } else {
      switch_to(previous_, note_);
      interval_ = std::min(2 * interval_, 64);
    }
    probing_ = 0;
    windows_ = 0;
    reference_cost_ = cost_[static_cast<std::size_t>(current_ - 1)];
    return;
  }
  mine = mine > 0 ? 0.5 * mine + 0.5 * cost : cost;
  reference_cost_ = reference_cost_ > 0 ? std::min(reference_cost_, mine) : mine;
  // Two windows in a row 25 % slower than the team's best: a process started next to the run, say
  // (one slow window is as often the host's noise).
  slow_windows_ = cost > 1.25 * reference_cost_ ? slow_windows_ + 1 : 0;
  const bool slowed = slow_windows_ >= 2;
  if (++windows_ < interval_ && !slowed) return;
  slow_windows_ = 0;
  int candidate = current_ + next_direction_;
  if (candidate < 1 || candidate > cap_) candidate = current_ - next_direction_;
  next_direction_ = -next_direction_;
  if (candidate < 1 || candidate > cap_) return;
  previous_ = current_;
  probing_ = candidate;
  current_ = candidate;
  warming_ = true;
}

}  // namespace vibroheap::dem
