// Shared by the compute shaders: the flat index of this invocation in a dispatch that
// ComputeProgram::dispatch spread over two axes (no axis may exceed 65535 groups). Include it
// after the shader's local_size layout (gl_WorkGroupSize is declared by that line).
uint dispatchIndex() {
    return (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
}
