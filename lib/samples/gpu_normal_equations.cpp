#include "samples/gpu_normal_equations.h"

#include <algorithm>

#include "gpu/chunk_plan.h"
#include "gpu/shaders.h"
#include "samples/gpu_chunk.h"
#include "samples/moments.h"

namespace relume::samples {

Expected<GpuNormalEquations> GpuNormalEquations::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto program = gpu::loadComputeProgram("accumulate_basis.comp");
    if (!program) return std::unexpected(program.error());
    return GpuNormalEquations(context, std::move(*program));
}

Status GpuNormalEquations::build(model::ReflectanceModel model, model::FitDomain domain, const model::Mesh& mesh,
                                 const SampleStore& store, NormalEquations& out, const GpuMomentsOptions& options,
                                 const Job& job, std::shared_ptr<const model::LearnedBasis> learned) {
    const model::ModelInfo& info = model::modelInfo(model);
    if (model::isPolynomial(model) && domain == model::FitDomain::Linear)
        return fail("internal: the polynomial models in linear RGB accumulate moments (GpuMoments)");
    if (info.learnedBasis && !(learned && learned->valid() && learned->terms == info.terms))
        learned = NormalEquations::basisFor(model, domain, mesh, store, job.threads());
    out.prepare(model, domain, mesh.vertexCount(), learned, store);
    return accumulate(mesh, accumulationInput(store), false, 1.0, out, options, job);
}

Status GpuNormalEquations::add(const model::Mesh& mesh, const PhotoSamples& photo, double sign,
                               NormalEquations& equations, const GpuMomentsOptions& options, const Job& job) {
    if (equations.vertexCount() != mesh.vertexCount() || photo.vertexCount() != mesh.vertexCount())
        return fail("internal: the normal equations, the photo's samples and the mesh differ in their vertex count");
    if (sign != 1.0 && sign != -1.0) return fail("internal: a photo is added with sign +1 or taken out with -1");
    return accumulate(mesh, accumulationInput(photo), true, sign, equations, options, job);
}

Status GpuNormalEquations::accumulate(const model::Mesh& mesh, const GpuAccumulationInput& input, bool addTo,
                                      double sign, NormalEquations& out, const GpuMomentsOptions& options,
                                      const Job& job) {
    if (auto st = m_context->makeCurrent(); !st) return st;
    const std::size_t n = mesh.vertexCount();
    m_lastChunks = 0;
    if (n == 0) return {};
    const model::ReflectanceModel model = out.model();
    const model::FitDomain domain = out.domain();
    const model::ModelInfo& info = model::modelInfo(model);
    const auto& learned = out.learnedBasis();
    const std::size_t photoCount = input.photos.size();
    // The CPU's sRGB tables (sampleInDomain), one per range exponent up to the largest of the
    // photos; one float when the domain is linear.
    std::vector<float> srgb{0.0f};
    if (domain == model::FitDomain::Srgb) {
        int largest = 0;
        for (const auto* photo : input.photos) largest = std::max(largest, photo->rangeExponent());
        srgb.clear();
        for (int e = 0; e <= largest; ++e) srgb.insert(srgb.end(), srgbEncodings(e).begin(), srgbEncodings(e).end());
    }
    const std::vector<float> basis = learned ? learned->values : std::vector<float>{0.0f};

    const auto& gl = m_context->info();
    const std::size_t stride = out.stride();
    // Per vertex: three vec4 of geometry, the row, the count, and every photo's bit index and sample.
    const std::size_t perVertex = 12 * sizeof(float) + stride * sizeof(double) + 4 + photoCount * 7;
    std::size_t chunk = gpu::chunkVertices(gl, options.memoryBudget, n, perVertex,
                                           std::max<std::size_t>(6 * photoCount, stride * sizeof(double)));

    auto centerBuffer = gpu::uploadBuffer(input.centers.data(), input.centers.size() * sizeof(float));
    auto srgbBuffer = gpu::uploadBuffer(srgb.data(), srgb.size() * sizeof(float));
    auto basisBuffer = gpu::uploadBuffer(basis.data(), basis.size() * sizeof(float));
    for (auto* b : {&centerBuffer, &srgbBuffer, &basisBuffer})
        if (!*b) return std::unexpected(b->error());
    m_program.set("uPhotoCount", static_cast<std::uint32_t>(photoCount));
    m_program.set("uAdd", addTo ? 1 : 0);
    m_program.set("uSign", sign);
    m_program.set("uModel", static_cast<int>(model));
    m_program.set("uTerms", info.terms);
    m_program.set("uSrgb", domain == model::FitDomain::Srgb ? 1 : 0);
    m_program.set("uLearnedGrid", learned ? learned->grid : 0);

    GpuChunkSamples chunkSamples;
    std::vector<float> vertices;
    const char* stage = addTo ? "adding a photo to the normal equations on the GPU"
                              : "accumulating the normal equations on the GPU";
    for (std::size_t begin = 0; begin < n;) {
        job.checkCancelled();
        job.report(static_cast<double>(begin) / n, stage);
        const std::size_t count = std::min(chunk, n - begin);
        gatherChunkSamples(input.photos, input.groupOf, begin, count, chunkSamples);
        vertices.clear();
        for (std::size_t v = begin; v < begin + count; ++v)
            for (const model::Vec3f* p : {&mesh.positions[v], &mesh.normals[v], &mesh.frameNormal(v)})
                vertices.insert(vertices.end(), {p->x(), p->y(), p->z(), 0.0f});
        auto vertexBuffer = gpu::uploadBuffer(vertices.data(), vertices.size() * sizeof(float));
        auto samples = uploadChunkSamples(chunkSamples);
        auto rows = chunkSums(addTo, out.data() + begin * stride, count * stride * sizeof(double));
        auto counts = chunkSums(addTo, out.countData() + begin, count * sizeof(std::uint32_t));
        const Error* refused = nullptr;
        for (const Error* e : {errorOf(vertexBuffer), errorOf(samples), errorOf(rows), errorOf(counts)})
            if (e) refused = e;
        if (refused) {
            // The driver ran out of memory: the same vertices again in chunks half as large.
            if (auto st = halveChunk(chunk, "the GPU normal equations", refused->message); !st) return st;
            continue;
        }
        vertexBuffer->bindStorage(0);
        samples->bind(1);
        centerBuffer->bindStorage(5);
        rows->bindStorage(6);
        counts->bindStorage(7);
        basisBuffer->bindStorage(8);
        srgbBuffer->bindStorage(9);
        m_program.set("uCount", static_cast<std::uint32_t>(count));
        m_program.set("uStride", static_cast<std::uint32_t>(stride));
        m_program.dispatch(count);
        if (auto st = rows->download(0, count * stride * sizeof(double), out.data() + begin * stride); !st) return st;
        if (auto st = counts->download(0, count * sizeof(std::uint32_t), out.countData() + begin); !st) return st;
        ++m_lastChunks;
        begin += count;
    }
    job.report(1.0, stage);
    return {};
}

}  // namespace relume::samples
