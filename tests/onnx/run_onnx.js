// Runs an ONNX model in ONNX Runtime (npm's onnxruntime-node, CPU) on float32
// observations from a file; writes each output as float64 values to
// OUT-<name>.f64 and prints the inputs' and outputs' names, types and shapes as
// JSON: the independent check of pse's ONNX export (tests/onnx_export_test.cc).
//   node run_onnx.js MODEL.onnx OBS.f32 ROWS COLS OUT
'use strict';
const fs = require('fs');
const ort = require('onnxruntime-node');

async function main() {
  const [model, obsFile, rowsText, colsText, out] = process.argv.slice(2);
  const rows = Number(rowsText), cols = Number(colsText);
  const bytes = fs.readFileSync(obsFile);
  if (bytes.length !== rows * cols * 4) throw new Error(`${obsFile}: ${bytes.length} bytes, want ${rows * cols * 4}`);
  const obs = new Float32Array(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length));
  const session = await ort.InferenceSession.create(model);
  const outputs = await session.run({obs: new ort.Tensor('float32', obs, [rows, cols])});
  const result = {inputs: session.inputNames, outputs: {}};
  for (const name of session.outputNames) {
    const t = outputs[name];
    result.outputs[name] = {type: t.type, dims: t.dims};
    fs.writeFileSync(`${out}-${name}.f64`, Buffer.from(Float64Array.from(t.data, Number).buffer));
  }
  process.stdout.write(JSON.stringify(result));
}

main().catch((e) => {
  process.stderr.write(`run_onnx.js: ${e.stack || e}\n`);
  process.exit(1);
});
