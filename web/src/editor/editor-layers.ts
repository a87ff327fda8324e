/** Which parts of the editor's figure are drawn. Hidden parts cannot be hovered either. */
export interface EditorLayers {
  mesh: boolean;
  pinning: boolean;
  cells: boolean;
  peaks: boolean;
  valleys: boolean;
  emitters: boolean;
  /** The keyed trails: where keyed emitters' origins and directions go over their keys. */
  keyedPaths: boolean;
}

export const EDITOR_LAYER_DEFAULTS: EditorLayers = {
  mesh: true,
  pinning: true,
  cells: true,
  peaks: true,
  valleys: true,
  emitters: true,
  keyedPaths: true,
};
