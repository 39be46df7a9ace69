"""
ROS 2 parameter services on the dds backend: what ``ros2 param list/get/set/describe`` call.

``~/list_parameters``, ``~/get_parameters``, ``~/set_parameters``,
``~/set_parameters_atomically``, ``~/describe_parameters`` and ``~/get_parameter_types``
(rclpy's parameter client, hence ``ros2 param``, waits for all six) with the rcl_interfaces
types as ROS 2 puts them on DDS (``rcl_interfaces::srv::dds_::ListParameters_Request_`` ...),
in rmw_cyclonedds' request/reply layout (a ``{uint64 guid; int64 seq}`` header in front of
each body), so Cyclone-based ROS tools can call them. A set goes through
:meth:`Runtime.set_parameter`: type, range and read-only rules, then the node's live-change
callbacks.

Note: no ``from __future__ import annotations`` here (cyclonedds-python issue 305).
"""
from dataclasses import dataclass
from typing import Any, Dict, List

import cyclonedds.idl as idl
import cyclonedds.idl.types as types

from pf_ros.runtime import parameters as P
from pf_ros.runtime.parameters import ParamSpec
from pf_ros.runtime.typehash import PARAMETER_SERVICE_HASHES

MSG = 'rcl_interfaces::msg::dds_::'
SRV = 'rcl_interfaces::srv::dds_::'


@dataclass
class ParameterValue(idl.IdlStruct, typename=MSG + 'ParameterValue_'):
    """rcl_interfaces/msg/ParameterValue."""

    type: types.uint8  # noqa: A003 - the ROS field name
    bool_value: bool
    integer_value: types.int64
    double_value: types.float64
    string_value: str
    byte_array_value: types.sequence[types.uint8]
    bool_array_value: types.sequence[bool]
    integer_array_value: types.sequence[types.int64]
    double_array_value: types.sequence[types.float64]
    string_array_value: types.sequence[str]


@dataclass
class Parameter(idl.IdlStruct, typename=MSG + 'Parameter_'):
    """rcl_interfaces/msg/Parameter."""

    name: str
    value: ParameterValue


@dataclass
class FloatingPointRange(idl.IdlStruct, typename=MSG + 'FloatingPointRange_'):
    """rcl_interfaces/msg/FloatingPointRange."""

    from_value: types.float64
    to_value: types.float64
    step: types.float64


@dataclass
class IntegerRange(idl.IdlStruct, typename=MSG + 'IntegerRange_'):
    """rcl_interfaces/msg/IntegerRange."""

    from_value: types.int64
    to_value: types.int64
    step: types.uint64


@dataclass
class ParameterDescriptor(idl.IdlStruct, typename=MSG + 'ParameterDescriptor_'):
    """rcl_interfaces/msg/ParameterDescriptor."""

    name: str
    type: types.uint8  # noqa: A003 - the ROS field name
    description: str
    additional_constraints: str
    read_only: bool
    dynamic_typing: bool
    floating_point_range: types.sequence[FloatingPointRange, 1]
    integer_range: types.sequence[IntegerRange, 1]


@dataclass
class SetParametersResult(idl.IdlStruct, typename=MSG + 'SetParametersResult_'):
    """rcl_interfaces/msg/SetParametersResult."""

    successful: bool
    reason: str


@dataclass
class ListParametersResult(idl.IdlStruct, typename=MSG + 'ListParametersResult_'):
    """rcl_interfaces/msg/ListParametersResult."""

    names: types.sequence[str]
    prefixes: types.sequence[str]


@dataclass
class ListParametersRequest(idl.IdlStruct, typename=SRV + 'ListParameters_Request_'):
    """ListParameters request, with rmw_cyclonedds' request header."""

    client_guid: types.uint64
    sequence: types.int64
    prefixes: types.sequence[str]
    depth: types.uint64


@dataclass
class ListParametersResponse(idl.IdlStruct, typename=SRV + 'ListParameters_Response_'):
    """ListParameters response."""

    client_guid: types.uint64
    sequence: types.int64
    result: ListParametersResult


@dataclass
class GetParametersRequest(idl.IdlStruct, typename=SRV + 'GetParameters_Request_'):
    """GetParameters request."""

    client_guid: types.uint64
    sequence: types.int64
    names: types.sequence[str]


@dataclass
class GetParametersResponse(idl.IdlStruct, typename=SRV + 'GetParameters_Response_'):
    """GetParameters response."""

    client_guid: types.uint64
    sequence: types.int64
    values: types.sequence[ParameterValue]


@dataclass
class SetParametersRequest(idl.IdlStruct, typename=SRV + 'SetParameters_Request_'):
    """SetParameters request."""

    client_guid: types.uint64
    sequence: types.int64
    parameters: types.sequence[Parameter]


@dataclass
class SetParametersResponse(idl.IdlStruct, typename=SRV + 'SetParameters_Response_'):
    """SetParameters response."""

    client_guid: types.uint64
    sequence: types.int64
    results: types.sequence[SetParametersResult]


@dataclass
class SetParametersAtomicallyRequest(idl.IdlStruct,
                                     typename=SRV + 'SetParametersAtomically_Request_'):
    """SetParametersAtomically request."""

    client_guid: types.uint64
    sequence: types.int64
    parameters: types.sequence[Parameter]


@dataclass
class SetParametersAtomicallyResponse(idl.IdlStruct,
                                      typename=SRV + 'SetParametersAtomically_Response_'):
    """SetParametersAtomically response."""

    client_guid: types.uint64
    sequence: types.int64
    result: SetParametersResult


@dataclass
class DescribeParametersRequest(idl.IdlStruct, typename=SRV + 'DescribeParameters_Request_'):
    """DescribeParameters request."""

    client_guid: types.uint64
    sequence: types.int64
    names: types.sequence[str]


@dataclass
class DescribeParametersResponse(idl.IdlStruct,
                                 typename=SRV + 'DescribeParameters_Response_'):
    """DescribeParameters response."""

    client_guid: types.uint64
    sequence: types.int64
    descriptors: types.sequence[ParameterDescriptor]


@dataclass
class GetParameterTypesRequest(idl.IdlStruct, typename=SRV + 'GetParameterTypes_Request_'):
    """GetParameterTypes request."""

    client_guid: types.uint64
    sequence: types.int64
    names: types.sequence[str]


@dataclass
class GetParameterTypesResponse(idl.IdlStruct, typename=SRV + 'GetParameterTypes_Response_'):
    """GetParameterTypes response."""

    client_guid: types.uint64
    sequence: types.int64
    types: types.sequence[types.uint8]


def to_value(value: Any) -> ParameterValue:
    """Return a Python parameter value as a ParameterValue (NOT_SET for None)."""
    kind = P.type_of(value)
    pv = ParameterValue(type=kind, bool_value=False, integer_value=0, double_value=0.0,
                        string_value='', byte_array_value=[], bool_array_value=[],
                        integer_array_value=[], double_array_value=[], string_array_value=[])
    slot = {P.BOOL: 'bool_value', P.INTEGER: 'integer_value', P.DOUBLE: 'double_value',
            P.STRING: 'string_value', P.BYTE_ARRAY: 'byte_array_value',
            P.BOOL_ARRAY: 'bool_array_value', P.INTEGER_ARRAY: 'integer_array_value',
            P.DOUBLE_ARRAY: 'double_array_value', P.STRING_ARRAY: 'string_array_value'}
    if kind in slot:
        setattr(pv, slot[kind], list(value) if kind >= P.BYTE_ARRAY else value)
    return pv


def from_value(pv: ParameterValue) -> Any:
    """Return the Python value of a ParameterValue (None when NOT_SET or of an unknown type)."""
    return {P.BOOL: lambda: bool(pv.bool_value), P.INTEGER: lambda: int(pv.integer_value),
            P.DOUBLE: lambda: float(pv.double_value), P.STRING: lambda: str(pv.string_value),
            P.BYTE_ARRAY: lambda: bytes(pv.byte_array_value),
            P.BOOL_ARRAY: lambda: [bool(v) for v in pv.bool_array_value],
            P.INTEGER_ARRAY: lambda: [int(v) for v in pv.integer_array_value],
            P.DOUBLE_ARRAY: lambda: [float(v) for v in pv.double_array_value],
            P.STRING_ARRAY: lambda: [str(v) for v in pv.string_array_value],
            }.get(pv.type, lambda: None)()


def to_descriptor(name: str, spec: ParamSpec) -> ParameterDescriptor:
    """Return the ParameterDescriptor of a declared parameter."""
    d = ParameterDescriptor(name=name, type=spec.param_type, description=spec.description,
                            additional_constraints=spec.additional_constraints(),
                            read_only=spec.read_only, dynamic_typing=False,
                            floating_point_range=[], integer_range=[])
    if spec.low is not None and spec.high is not None:
        if spec.param_type == P.DOUBLE:
            d.floating_point_range = [FloatingPointRange(float(spec.low), float(spec.high), 0.0)]
        elif spec.param_type == P.INTEGER:
            d.integer_range = [IntegerRange(int(spec.low), int(spec.high), 1)]
    return d


class ParameterServices:
    """The six parameter services of one DdsRuntime (served from its spin thread)."""

    SERVICES = {
        'list_parameters': ('ListParameters', ListParametersRequest, ListParametersResponse),
        'get_parameters': ('GetParameters', GetParametersRequest, GetParametersResponse),
        'set_parameters': ('SetParameters', SetParametersRequest, SetParametersResponse),
        # rclpy's parameter client (ros2 param) waits for all six services, this one included
        'set_parameters_atomically': ('SetParametersAtomically', SetParametersAtomicallyRequest,
                                      SetParametersAtomicallyResponse),
        'describe_parameters': ('DescribeParameters', DescribeParametersRequest,
                                DescribeParametersResponse),
        'get_parameter_types': ('GetParameterTypes', GetParameterTypesRequest,
                                GetParameterTypesResponse),
    }

    def __init__(self, rt: Any):
        self.rt = rt
        for name, (srv, req_cls, rep_cls) in self.SERVICES.items():
            req_hash, rep_hash = PARAMETER_SERVICE_HASHES[srv]
            rt.serve('~/' + name, req_cls, rep_cls, req_hash, rep_hash,
                     getattr(self, '_' + name))

    def _list_parameters(self, req: ListParametersRequest) -> Dict[str, Any]:
        prefixes = list(req.prefixes)
        names = [n for n in sorted(self.rt.parameters())
                 if not prefixes or any(n == p or n.startswith(p + '.') for p in prefixes)]
        if req.depth:
            names = [n for n in names if n.count('.') < req.depth]
        groups = sorted({n.rsplit('.', 1)[0] for n in names if '.' in n})
        return {'result': ListParametersResult(names=names, prefixes=groups)}

    def _get_parameters(self, req: GetParametersRequest) -> Dict[str, Any]:
        values = self.rt.parameters()
        return {'values': [to_value(values.get(n)) for n in req.names]}

    def _set_parameters(self, req: SetParametersRequest) -> Dict[str, Any]:
        results: List[SetParametersResult] = []
        for p in req.parameters:
            ok, reason = self.rt.set_parameter(p.name, from_value(p.value))
            results.append(SetParametersResult(successful=ok, reason=reason))
        return {'results': results}

    def _set_parameters_atomically(self, req: SetParametersAtomicallyRequest) -> Dict[str, Any]:
        """All or none: nothing is applied when one of the values is refused."""
        values = [(p.name, from_value(p.value)) for p in req.parameters]
        ok, reason = self.rt.set_parameters_atomically(values)
        return {'result': SetParametersResult(successful=ok, reason=reason)}

    def _describe_parameters(self, req: DescribeParametersRequest) -> Dict[str, Any]:
        out = []
        for n in req.names:
            try:
                out.append(to_descriptor(n, self.rt.describe_parameter(n)))
            except KeyError:
                out.append(ParameterDescriptor(n, P.NOT_SET, '', '', False, False, [], []))
        return {'descriptors': out}

    def _get_parameter_types(self, req: GetParameterTypesRequest) -> Dict[str, Any]:
        values = self.rt.parameters()
        return {'types': [P.type_of(values[n]) if n in values else P.NOT_SET
                          for n in req.names]}
