#include "pipeline/capture_run.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <fstream>
#include <iterator>

namespace relume::pipeline {
namespace fs = std::filesystem;

void Inbox::push(capture::CaptureEvent e) {
    {
        std::lock_guard lock(m_mutex);
        m_events.push_back(std::move(e));
    }
    m_ready.notify_all();
}

std::vector<capture::CaptureEvent> Inbox::take(std::chrono::milliseconds wait) {
    std::unique_lock lock(m_mutex);
    m_ready.wait_for(lock, wait, [&] { return !m_events.empty(); });
    std::vector<capture::CaptureEvent> out(std::make_move_iterator(m_events.begin()), std::make_move_iterator(m_events.end()));
    m_events.clear();
    return out;
}

bool isRawName(const std::string& name) {
    std::string ext = fs::path(name).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    static const std::vector<std::string> raws{".nef", ".nrw", ".cr2", ".cr3", ".arw", ".dng", ".orf", ".raf", ".rw2", ".pef", ".srw"};
    return std::find(raws.begin(), raws.end(), ext) != raws.end();
}

CaptureRun::CaptureRun(Session& session, ShotOptions options, RunOutput output)
    : m_session(session), m_processor(session, std::move(options)), m_output(std::move(output)) {}

bool CaptureRun::alreadyRegistered(const capture::StagedFile& f) const {
    std::error_code ec;
    for (const auto& p : m_session.project().photos) {
        if (p.view != f.view || p.originalName != f.originalName) continue;
        const fs::path file = m_session.photoPath(p);
        if (fs::file_size(file, ec) != f.bytes || ec) continue;
        std::ifstream a(file, std::ios::binary), b(f.path, std::ios::binary);
        if (std::equal(std::istreambuf_iterator<char>(a), std::istreambuf_iterator<char>(), std::istreambuf_iterator<char>(b)))
            return true;
    }
    return false;
}

capture::Recovery CaptureRun::recover() {
    capture::Recovery r = capture::recoverIncoming(m_session.folder());
    std::vector<capture::StagedFile> kept;
    for (const auto& f : r.complete) {
        if (static_cast<std::size_t>(f.view) >= m_session.project().views.size()) continue;
        if (alreadyRegistered(f)) {  // a crash between the journal and the staged file's removal
            std::error_code ec;
            fs::remove(f.path, ec);
            continue;
        }
        if (auto id = registerStaged(f, -1)) kept.push_back(f);
    }
    r.complete = kept;
    return r;
}

Expected<int> CaptureRun::registerStaged(const capture::StagedFile& f, int shot) {
    const auto started = std::chrono::steady_clock::now();
    auto id = m_processor.registerShot(f);
    if (!id) {
        if (m_output.notRegistered) m_output.notRegistered(f, id.error());
        return id;
    }
    ++m_registered;
    m_waiting[shot].push_back(*id);
    m_arrivals[*id] = {f.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), f.bytes};
    return id;
}

void CaptureRun::handle(const capture::CaptureEvent& e, const Job& job) {
    if (const auto* f = std::get_if<capture::FileArrived>(&e)) {
        if (!f->outcome.staged) return;  // the client reports it; nothing reached the project
        (void)registerStaged(*f->outcome.staged, f->shot);
        return;
    }
    if (const auto* s = std::get_if<capture::ShotFinished>(&e)) {
        processShot(s->shot, job);
        if (s->shot != -1) processShot(-1, job);  // recovered shots, after the first live one
    }
}

void CaptureRun::processShot(int shot, const Job& job) {
    auto it = m_waiting.find(shot);
    if (it == m_waiting.end()) return;
    std::vector<int> photos = std::move(it->second);
    m_waiting.erase(it);
    // Of a RAW+JPEG pair (one stem), the RAW is fitted: linear 16-bit data, no tone curve. The
    // JPEG waits for it: skipped once the RAW went through, fitted in its stead when it did not.
    const auto stemOf = [&](int id) {
        const model::Photo* p = m_session.project().findPhoto(id);
        return p ? fs::path(p->originalName).stem().string() : std::string();
    };
    const auto raw = [&](int id) {
        const model::Photo* p = m_session.project().findPhoto(id);
        return p && isRawName(p->originalName);
    };
    std::vector<int> raws, others;
    for (int id : photos) (raw(id) ? raws : others).push_back(id);
    std::set<std::string> rawsThrough;  // stems whose RAW was lit and fitted
    for (int id : raws)
        if (ShotReport r = report(id, job); r.status && r.light && r.light->status == model::LightStatus::Ok)
            rawsThrough.insert(stemOf(id));
    for (int id : others) {
        if (rawsThrough.contains(stemOf(id))) {
            const model::Photo* p = m_session.project().findPhoto(id);
            const std::string note = p->originalName + " is the JPEG of a RAW+JPEG pair: kept in the project, not fitted";
            if (auto st = m_session.setRole({id}, model::PhotoRole::Skipped); st && m_output.skipped) m_output.skipped(id, note);
            m_arrivals.erase(id);
            continue;
        }
        report(id, job);
    }
}

ShotReport CaptureRun::report(int id, const Job& job) {
    ShotReport r = m_processor.process(id, job);
    const Arrival a = m_arrivals[id];
    r.times.download = a.downloadSeconds;
    r.times.registered = a.registerSeconds;
    r.bytes = a.bytes;
    m_arrivals.erase(id);
    ++m_processed;
    if (m_output.shot) m_output.shot(r);
    return r;
}

}  // namespace relume::pipeline
