// The export library (issue 5): bake frames from the core and write glb (exact or compact), PC2 +
// OBJ. The same code runs in Node (bake CLI, tests, benchmark) and in the browser (export worker).
// See docs/export.md for the formats.
export { bakeFrames, BAKE_FRAMES_DEFAULTS } from './bake-frames.js';
export type { BakeFramesOptions } from './bake-frames.js';
export { capsuleMesh, CAPSULE_MESH_DEFAULTS } from './capsule-mesh.js';
export type { CapsuleMeshOptions, TriangleMesh } from './capsule-mesh.js';
export { estimateExportSize, ESTIMATE_EXPORT_SIZE_DEFAULTS } from './estimate-export-size.js';
export type { EstimateExportSizeOptions, SizeEstimate } from './estimate-export-size.js';
export { encodeBake, exportAnimation, EXPORT_ANIMATION_DEFAULTS, EXPORT_FORMATS } from './export-animation.js';
export type { ExportAnimationOptions } from './export-animation.js';
export { factorOffsets, FACTOR_OFFSETS_DEFAULTS } from './factor-offsets.js';
export type { FactorOffsetsOptions, OffsetFactors } from './factor-offsets.js';
export { readRecipe, recipeLink, RecipeError } from './read-recipe.js';
export type { ReadRecipeOptions } from './read-recipe.js';
export { recipeTiming } from './recipe-timing.js';
export { runExportInWorker, RUN_EXPORT_IN_WORKER_DEFAULTS } from './run-export-in-worker.js';
export type { ExportJob, RunExportInWorkerOptions } from './run-export-in-worker.js';
export { writeCompactGlb, WRITE_COMPACT_GLB_DEFAULTS } from './write-compact-glb.js';
export type { CompactGlbOutput, WriteCompactGlbOptions } from './write-compact-glb.js';
export { writeGlb, WRITE_GLB_DEFAULTS } from './write-glb.js';
export type { GlbOutput, WriteGlbOptions } from './write-glb.js';
export { writeObj, WRITE_OBJ_DEFAULTS } from './write-obj.js';
export type { WriteObjOptions } from './write-obj.js';
export { writePc2, WRITE_PC2_DEFAULTS, PC2_HEADER_BYTES } from './write-pc2.js';
export type { WritePc2Options } from './write-pc2.js';
export { ExportCancelledError, ExportInputError } from './types.js';
export type { Bake, ExportError, ExportFile, ExportFormat, ExportProgress, ExportResult, FrameSource, ProgressCallback } from './types.js';
