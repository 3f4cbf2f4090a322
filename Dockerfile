# flexsph service, CPU image: PoCL from pip (pocl-binary-distribution, pyopencl's "pocl"
# extra) is the one OpenCL CPU runtime here; no Debian pocl-opencl-icd beside it.
#
#   docker build -t flexsph .
#   docker run -p 8000:8000 -e FLEXSPH_TOKEN=change-me -v flexsph-data:/data flexsph
#
# NVIDIA GPU: run with `--gpus all -e NVIDIA_DRIVER_CAPABILITIES=compute,utility`; the
# container toolkit mounts the driver's libnvidia-opencl.so.1 and the ICD file below makes
# pyopencl's ICD loader find it (GET /v1/devices then lists the GPU beside PoCL).
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 \
    FLEXSPH_HOST=0.0.0.0 FLEXSPH_PORT=8000 FLEXSPH_DATA_DIR=/data

RUN mkdir -p /etc/OpenCL/vendors \
    && echo "libnvidia-opencl.so.1" > /etc/OpenCL/vendors/nvidia.icd \
    && useradd --create-home --uid 1000 flexsph \
    && mkdir -p /data && chown flexsph /data

WORKDIR /app
COPY pyproject.toml README.md ./
COPY solver ./solver
COPY schemas ./schemas
COPY service ./service
COPY cases ./cases
RUN pip install --no-cache-dir .

USER flexsph
VOLUME /data
EXPOSE 8000
# Binding 0.0.0.0 needs FLEXSPH_TOKEN: the service refuses to start without one.
CMD ["python", "-m", "service"]
