"""
RIHS01 type hashes (REP 2016) of the ROS types the dds backend puts on the wire.

``rihs01`` follows rosidl_generator_type_description: SHA-256 of the type description as JSON
(``separators=(', ', ': ')``, default values left out). It reproduces the published Jazzy
hashes of std_msgs/msg/String, builtin_interfaces/msg/Time,
rmw_dds_common/msg/ParticipantEntitiesInfo and std_srvs/srv/Trigger_Request (see tests).
"""
import hashlib
import json
from typing import Dict, List, Sequence

# type_description_interfaces/msg/FieldType ids
NESTED, UINT8, INT32, UINT32, INT64, BOOL, STRING, BOUNDED_STRING = 1, 3, 6, 7, 8, 15, 17, 21
ARRAY, BOUNDED_SEQUENCE, UNBOUNDED_SEQUENCE = 48, 96, 144


def field(name: str, type_id: int, capacity: int = 0, string_capacity: int = 0,
          nested: str = '') -> Dict:
    return {'name': name, 'type': {'type_id': type_id, 'capacity': capacity,
                                   'string_capacity': string_capacity,
                                   'nested_type_name': nested}}


def type_description(name: str, fields: List[Dict]) -> Dict:
    return {'type_name': name, 'fields': fields}


def rihs01(top: Dict, referenced: Sequence[Dict] = ()) -> str:
    """``RIHS01_<sha256 hex>`` of a type and the types it references."""
    refs = sorted(referenced, key=lambda t: t['type_name'])
    text = json.dumps({'type_description': top, 'referenced_type_descriptions': refs},
                      separators=(', ', ': '))
    return 'RIHS01_' + hashlib.sha256(text.encode('utf-8')).hexdigest()


def user_data_for(type_hash: str) -> bytes:
    """Endpoint USER_DATA as ROS writes it."""
    return f'typehash={type_hash};'.encode('ascii')


STRING_MSG = type_description('std_msgs/msg/String', [field('data', STRING)])
TIME = type_description('builtin_interfaces/msg/Time',
                        [field('sec', INT32), field('nanosec', UINT32)])
GID = type_description('rmw_dds_common/msg/Gid', [field('data', UINT8 + ARRAY, 16)])
NODE_ENTITIES_INFO = type_description('rmw_dds_common/msg/NodeEntitiesInfo', [
    field('node_namespace', BOUNDED_STRING, 0, 256),
    field('node_name', BOUNDED_STRING, 0, 256),
    field('reader_gid_seq', NESTED + UNBOUNDED_SEQUENCE, nested='rmw_dds_common/msg/Gid'),
    field('writer_gid_seq', NESTED + UNBOUNDED_SEQUENCE, nested='rmw_dds_common/msg/Gid'),
])
PARTICIPANT_ENTITIES_INFO = type_description('rmw_dds_common/msg/ParticipantEntitiesInfo', [
    field('gid', NESTED, nested='rmw_dds_common/msg/Gid'),
    field('node_entities_info_seq', NESTED + UNBOUNDED_SEQUENCE,
          nested='rmw_dds_common/msg/NodeEntitiesInfo'),
])
TRIGGER_REQUEST = type_description('std_srvs/srv/Trigger_Request',
                                   [field('structure_needs_at_least_one_member', UINT8)])
TRIGGER_RESPONSE = type_description('std_srvs/srv/Trigger_Response',
                                    [field('success', BOOL), field('message', STRING)])
SERVICE_EVENT_INFO = type_description('service_msgs/msg/ServiceEventInfo', [
    field('event_type', UINT8),
    field('stamp', NESTED, nested='builtin_interfaces/msg/Time'),
    field('client_gid', UINT8 + ARRAY, 16),
    field('sequence_number', INT64),
])
TRIGGER_EVENT = type_description('std_srvs/srv/Trigger_Event', [
    field('info', NESTED, nested='service_msgs/msg/ServiceEventInfo'),
    field('request', NESTED + BOUNDED_SEQUENCE, 1, nested='std_srvs/srv/Trigger_Request'),
    field('response', NESTED + BOUNDED_SEQUENCE, 1, nested='std_srvs/srv/Trigger_Response'),
])
TRIGGER = type_description('std_srvs/srv/Trigger', [
    field('request_message', NESTED, nested='std_srvs/srv/Trigger_Request'),
    field('response_message', NESTED, nested='std_srvs/srv/Trigger_Response'),
    field('event_message', NESTED, nested='std_srvs/srv/Trigger_Event'),
])

STRING_HASH = rihs01(STRING_MSG)
PARTICIPANT_ENTITIES_INFO_HASH = rihs01(PARTICIPANT_ENTITIES_INFO, [GID, NODE_ENTITIES_INFO])
#: the service type's own hash (not what endpoints carry)
TRIGGER_HASH = rihs01(TRIGGER, [TRIGGER_REQUEST, TRIGGER_RESPONSE, TRIGGER_EVENT,
                                SERVICE_EVENT_INFO, TIME])
#: what rmw_cyclonedds puts in the USER_DATA of a service's request reader / reply writer
#: (seen on a Jazzy rclpy service: the request and response message hashes)
TRIGGER_REQUEST_HASH = rihs01(TRIGGER_REQUEST)
TRIGGER_RESPONSE_HASH = rihs01(TRIGGER_RESPONSE)

# -- rcl_interfaces: the parameter services that `ros2 param` calls -------------------------
INT8, UINT64, DOUBLE, BYTE = 2, 9, 11, 16
PARAMETER_VALUE = type_description('rcl_interfaces/msg/ParameterValue', [
    field('type', UINT8), field('bool_value', BOOL), field('integer_value', INT64),
    field('double_value', DOUBLE), field('string_value', STRING),
    field('byte_array_value', BYTE + UNBOUNDED_SEQUENCE),
    field('bool_array_value', BOOL + UNBOUNDED_SEQUENCE),
    field('integer_array_value', INT64 + UNBOUNDED_SEQUENCE),
    field('double_array_value', DOUBLE + UNBOUNDED_SEQUENCE),
    field('string_array_value', STRING + UNBOUNDED_SEQUENCE),
])
PARAMETER = type_description('rcl_interfaces/msg/Parameter', [
    field('name', STRING),
    field('value', NESTED, nested='rcl_interfaces/msg/ParameterValue'),
])
FLOATING_POINT_RANGE = type_description('rcl_interfaces/msg/FloatingPointRange', [
    field('from_value', DOUBLE), field('to_value', DOUBLE), field('step', DOUBLE)])
INTEGER_RANGE = type_description('rcl_interfaces/msg/IntegerRange', [
    field('from_value', INT64), field('to_value', INT64), field('step', UINT64)])
PARAMETER_DESCRIPTOR = type_description('rcl_interfaces/msg/ParameterDescriptor', [
    field('name', STRING), field('type', UINT8), field('description', STRING),
    field('additional_constraints', STRING), field('read_only', BOOL),
    field('dynamic_typing', BOOL),
    field('floating_point_range', NESTED + BOUNDED_SEQUENCE, 1,
          nested='rcl_interfaces/msg/FloatingPointRange'),
    field('integer_range', NESTED + BOUNDED_SEQUENCE, 1,
          nested='rcl_interfaces/msg/IntegerRange'),
])
SET_PARAMETERS_RESULT = type_description('rcl_interfaces/msg/SetParametersResult', [
    field('successful', BOOL), field('reason', STRING)])
LIST_PARAMETERS_RESULT = type_description('rcl_interfaces/msg/ListParametersResult', [
    field('names', STRING + UNBOUNDED_SEQUENCE), field('prefixes', STRING + UNBOUNDED_SEQUENCE)])


def _srv(name: str, fields: List[Dict]) -> Dict:
    return type_description('rcl_interfaces/srv/' + name, fields)


def _names(service: str) -> Dict:
    return _srv(service + '_Request', [field('names', STRING + UNBOUNDED_SEQUENCE)])


def _nested_seq(name: str, type_name: str) -> Dict:
    return field(name, NESTED + UNBOUNDED_SEQUENCE, nested=type_name)


#: service -> ((request description, referenced), (response description, referenced))
PARAMETER_SERVICES = {
    'ListParameters': (
        (_srv('ListParameters_Request', [field('prefixes', STRING + UNBOUNDED_SEQUENCE),
                                         field('depth', UINT64)]), []),
        (_srv('ListParameters_Response', [
            field('result', NESTED, nested='rcl_interfaces/msg/ListParametersResult')]),
         [LIST_PARAMETERS_RESULT])),
    'GetParameters': (
        (_names('GetParameters'), []),
        (_srv('GetParameters_Response',
              [_nested_seq('values', 'rcl_interfaces/msg/ParameterValue')]), [PARAMETER_VALUE])),
    'SetParameters': (
        (_srv('SetParameters_Request',
              [_nested_seq('parameters', 'rcl_interfaces/msg/Parameter')]),
         [PARAMETER, PARAMETER_VALUE]),
        (_srv('SetParameters_Response',
              [_nested_seq('results', 'rcl_interfaces/msg/SetParametersResult')]),
         [SET_PARAMETERS_RESULT])),
    'SetParametersAtomically': (
        (_srv('SetParametersAtomically_Request',
              [_nested_seq('parameters', 'rcl_interfaces/msg/Parameter')]),
         [PARAMETER, PARAMETER_VALUE]),
        (_srv('SetParametersAtomically_Response',
              [field('result', NESTED, nested='rcl_interfaces/msg/SetParametersResult')]),
         [SET_PARAMETERS_RESULT])),
    'DescribeParameters': (
        (_names('DescribeParameters'), []),
        (_srv('DescribeParameters_Response',
              [_nested_seq('descriptors', 'rcl_interfaces/msg/ParameterDescriptor')]),
         [PARAMETER_DESCRIPTOR, FLOATING_POINT_RANGE, INTEGER_RANGE])),
    'GetParameterTypes': (
        (_names('GetParameterTypes'), []),
        (_srv('GetParameterTypes_Response', [field('types', UINT8 + UNBOUNDED_SEQUENCE)]), [])),
}
#: service -> (request hash, response hash): what its endpoints carry in USER_DATA
PARAMETER_SERVICE_HASHES = {
    name: (rihs01(*req), rihs01(*rep)) for name, (req, rep) in PARAMETER_SERVICES.items()}

# -- common_interfaces types the nodes publish beside the JSON protocol -------------------
FLOAT64 = DOUBLE
HEADER = type_description('std_msgs/msg/Header', [
    field('stamp', NESTED, nested='builtin_interfaces/msg/Time'), field('frame_id', STRING)])
MULTI_ARRAY_DIMENSION = type_description('std_msgs/msg/MultiArrayDimension', [
    field('label', STRING), field('size', UINT32), field('stride', UINT32)])
MULTI_ARRAY_LAYOUT = type_description('std_msgs/msg/MultiArrayLayout', [
    field('dim', NESTED + UNBOUNDED_SEQUENCE, nested='std_msgs/msg/MultiArrayDimension'),
    field('data_offset', UINT32)])
FLOAT64_MULTI_ARRAY = type_description('std_msgs/msg/Float64MultiArray', [
    field('layout', NESTED, nested='std_msgs/msg/MultiArrayLayout'),
    field('data', FLOAT64 + UNBOUNDED_SEQUENCE)])
JOINT_STATE = type_description('sensor_msgs/msg/JointState', [
    field('header', NESTED, nested='std_msgs/msg/Header'),
    field('name', STRING + UNBOUNDED_SEQUENCE), field('position', FLOAT64 + UNBOUNDED_SEQUENCE),
    field('velocity', FLOAT64 + UNBOUNDED_SEQUENCE),
    field('effort', FLOAT64 + UNBOUNDED_SEQUENCE)])
KEY_VALUE = type_description('diagnostic_msgs/msg/KeyValue', [
    field('key', STRING), field('value', STRING)])
DIAGNOSTIC_STATUS = type_description('diagnostic_msgs/msg/DiagnosticStatus', [
    field('level', BYTE), field('name', STRING), field('message', STRING),
    field('hardware_id', STRING),
    field('values', NESTED + UNBOUNDED_SEQUENCE, nested='diagnostic_msgs/msg/KeyValue')])
DIAGNOSTIC_ARRAY = type_description('diagnostic_msgs/msg/DiagnosticArray', [
    field('header', NESTED, nested='std_msgs/msg/Header'),
    field('status', NESTED + UNBOUNDED_SEQUENCE,
          nested='diagnostic_msgs/msg/DiagnosticStatus')])

#: ROS type name -> the RIHS01 hash its endpoints carry
MESSAGE_HASHES = {
    'std_msgs/msg/String': STRING_HASH,
    'std_msgs/msg/Float64MultiArray': rihs01(FLOAT64_MULTI_ARRAY,
                                             [MULTI_ARRAY_LAYOUT, MULTI_ARRAY_DIMENSION]),
    'sensor_msgs/msg/JointState': rihs01(JOINT_STATE, [HEADER, TIME]),
    'diagnostic_msgs/msg/DiagnosticArray': rihs01(DIAGNOSTIC_ARRAY, [
        HEADER, TIME, DIAGNOSTIC_STATUS, KEY_VALUE]),
}
