// Captures into an existing project from a camera whose third download never ends, printing
// "stalled" once it hangs half way, so that a test can kill -9 it there (test_capture_crash.cpp).
//   capture_crash_helper PROJECT JPEG1 JPEG2 JPEG3
#include <cstdio>
#include <iostream>

#include "capture/capture_driver.h"
#include "support/fault_camera.h"

int main(int argc, char** argv) {
    using namespace relume;
    if (argc != 5) {
        std::cerr << "usage: capture_crash_helper PROJECT JPEG1 JPEG2 JPEG3\n";
        return 2;
    }
    auto session = pipeline::Session::open(argv[1]);
    if (!session) {
        std::cerr << session.error().message << "\n";
        return 1;
    }
    auto rig = std::make_shared<test::FakeRig>();
    for (int i = 2; i < 5; ++i) {
        const std::string path = argv[i];
        rig->shots.push_back({{{std::filesystem::path(path).filename().string(), test::fileBytes(path)}},
                              i == 4 ? test::Fault::StallForever : test::Fault::None});
    }
    rig->onStall = [] {
        std::cout << "stalled" << std::endl;
    };
    test::CaptureDriver capture(*session, test::fakeDriver(rig));
    if (!capture.connect()) return 1;
    for (int i = 0; i < 3; ++i) {
        capture.shoot();
        std::cout << "shot " << i + 1 << " done, photos " << session->project().photos.size() << std::endl;
    }
    return 0;
}
