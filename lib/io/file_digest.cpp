#include "io/file_digest.h"

#include <openssl/evp.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

namespace relume::io {

Expected<FileDigest> digestFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return fail(ErrorCode::Unreadable, path.string() + ": cannot be read (" + std::strerror(errno) + ")");
    const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
    if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1) return fail("SHA-256 is not available");
    FileDigest d;
    std::vector<char> buffer(1 << 20);
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        const auto got = static_cast<std::size_t>(in.gcount());
        if (got == 0) break;
        EVP_DigestUpdate(ctx.get(), buffer.data(), got);
        d.bytes += got;
    }
    if (in.bad()) return fail(ErrorCode::Unreadable, path.string() + ": read failed while hashing it");
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int length = 0;
    EVP_DigestFinal_ex(ctx.get(), digest, &length);
    static const char* hex = "0123456789abcdef";
    d.sha256.reserve(2 * length);
    for (unsigned int i = 0; i < length; ++i) {
        d.sha256 += hex[digest[i] >> 4];
        d.sha256 += hex[digest[i] & 15];
    }
    return d;
}

}  // namespace relume::io
