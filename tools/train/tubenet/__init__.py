"""TubeNet: SILBench's small single-class, anchor-free, YOLO-style tube detector.

The modules, in the order a training run uses them:

    data         dataset files: data.yaml, image lists, YOLO labels, COCO ignore flags, meta
    preprocess   the Ultralytics letterbox, its inverse, tensor / cv2.dnn blob conversion
    dataset      the training data stream: cached images, augmentation, batches
    model        the network (presets 'n', 'p', 's'), anchor grid, MAC count
    assign_loss  task-aligned label assignment and the CIoU + L1 + BCE loss
    coco_eval    NMS, COCO-style AP / P / R / found-at-IoU evaluation
    export       ONNX export for OpenCV 4.6, cv2.dnn check and timing, digests
    train        EMA, optimiser, schedule, the epoch loop and the run folder's files

The instance segmenter (tools/train/train_segmenter.py, eval_seg_onnx.py) adds:

    seg_data     several datasets' objects and masks (meta/*.json + masks/*.png), eval truth
    seg_dataset  its training stream: jittered letterbox, biased crops, stride-4 mask targets
    seg_model    TubeSegNet: TubeNet + prototypes + mask coefficients (YOLOv8-seg layout)
    seg_loss     box/class loss (multi-class, flagged ignored) + YOLOv8-style mask loss
    seg_eval     decoding as perception's onnx_segmenter.cc, box and mask AP per class
    seg_export   two-output ONNX export, cv2.dnn check and timing
    seg_train    its trainer, epoch loop, log and exports

The entry points are tools/train/train_detector.py and tools/train/eval_onnx.py.
"""
import os

# Passive OpenMP waiting: on a shared 2-core machine spinning worker threads were ~4x slower
# than passive ones under load (set before torch loads libgomp; an explicit setting wins)
os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')
