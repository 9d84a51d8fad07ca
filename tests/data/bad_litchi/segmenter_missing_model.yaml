bench: litchi
assets_dir: ../../../assets
picking:
  segmenter: {kind: onnx, model: no_such_segmenter.onnx, input_size: 64}
