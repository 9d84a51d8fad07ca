bench: litchi
assets_dir: ../../../assets
picking:
  segmenter:
    kind: onnx
